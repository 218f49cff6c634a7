# plant-feet-lift-hands.yaml - keep both feet where the capture put them
# and lift both hands 1 unit, over the whole motion.  Written for the CMU
# 31-bone skeleton (root lowerback ... lhand ... lfoot ltoes, r...) and
# suitable for any walk: no frame numbers are named, so it fits a motion of
# any length.
#
# Why the feet use `offset: [0, 0, 0]` and not `pin`: a pin holds a foot on
# one spot for its whole frame range, which over a whole walk would drag the
# stepping foot back to where it started.  A zero offset keeps each foot on
# its own captured path ("planted" wherever the actor planted it) while the
# hand constraints pull on the upper body; `orientation: source` keeps the
# sole's angle as captured too.  To hold a foot still over one stance, give
# it `pin` and that stance's frames (see pin-feet.yaml).
#
# Lengths are in the skeleton's length units (CMU ":units length 0.45": one
# unit is 1/0.45 inch, about 5.6 cm); y is up.  On the CMU walks a 1-unit lift
# converges on every frame; 2 units already leaves the arm out of reach on
# some frames of the swing (amcik reports those frames as unreachable).

version: 1                   # required; the only version there is

solver:                      # every key optional; these are the defaults
  method: sdls               # pinv | dls | sdls (selectively damped)
  tolerance: 1.0e-4          # stop when every effector is this close (length units)
  orientation_tolerance: 0.01  # ... and within this of its orientation (degrees)
  max_iterations: 100        # per frame
  damping: 0.05              # the lambda of dls (unused by pinv and sdls)
  joint_limits: true         # keep channels inside the ASF limits
  stay_close: 0.01           # pull toward the source pose, so that unconstrained
                             # joints do not drift
  velocity_prior: 0.8        # start from most of the previous frame's correction
  max_jump: 4                # no channel steps more than 4 degrees beyond the source
  stiffness: anatomy         # wrists, hands, toes, neck stiffer than shoulders, hips
  coherence: 0               # the old repair passes, no longer needed

frames: all                  # default frames of every constraint below

root:                        # the root channels the solver may move
  translate: false           # try [y] to let the pelvis rise or sink; the feet
                             # constraints then keep the feet down
  rotate: false

constraints:
  - name: left-foot-planted
    effector: lfoot          # the END of lfoot: the ball of the foot, where ltoes starts
    chain: lfemur            # lfemur, ltibia and lfoot may move
    offset: [0, 0, 0]        # the captured position plus this
    orientation: source      # keep the captured orientation as well
  - name: right-foot-planted
    effector: rfoot
    chain: rfemur
    offset: [0, 0, 0]
    orientation: source
  - name: left-hand-lifted
    effector: lhand
    chain: lclavicle         # the clavicle, shoulder, elbow and wrist move
    offset: [0, 1.0, 0]      # 1 unit above the captured hand
    blend: 0                 # frames to ease in and out (none: the range is every frame)
    weight: 1.0              # relative importance when constraints conflict
  - name: right-hand-lifted
    effector: rhand
    chain: rclavicle
    offset: [0, 1.0, 0]
