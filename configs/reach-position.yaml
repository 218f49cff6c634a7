# reach-position.yaml - the `position` target: bring the right hand to a fixed
# point in the world for a few frames.  Written for the CMU 31-bone skeleton;
# the point suits the CMU subject-a walk, whose first frames have the right
# hand near (5.9, 16.2, -34.9).
#
# `position` is world coordinates in the skeleton's length units (y up),
# the frame the source motion is in: `amcik fk` prints where bones are.

version: 1

solver:
  method: dls                # damped least squares: steady when the point is out of reach
  damping: 0.1               # more damping, smaller steps near full stretch

constraints:
  - name: reach
    effector: rhand          # the END of rhand
    chain: rclavicle         # rclavicle, rhumerus, rradius, rwrist and rhand may move
    point: [0, 0, 0]         # a point fixed to the effector bone, relative to its end
                             # (rest-pose world axes); default 0: the end itself
    frames: "1-10"
    position: [7.0, 20.0, -31.0]
    blend: 3
