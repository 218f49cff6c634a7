# pin-feet.yaml - the `pin` target: hold each foot on one spot over a stance,
# removing foot skate.  Written for the CMU 31-bone skeleton.
#
# A pin holds the effector at the position it has in the source motion on
# the first frame of the range (`pin: first`) or at its mean over the range
# (`pin: mean`).  Give a pin only the frames where the foot is on the ground:
# over a whole walk it would drag the foot back to one spot.  The ranges
# below are the first stance of each foot in the CMU subject-a walk (frames
# where the toes' end moves less than 0.12 units a frame, read off
# `amcik fk --bones ltoes,rtoes`); find your motion's the same way.  Every
# range must lie inside the motion's frames, or amcik reports it before
# solving.

version: 1

root:
  translate: false           # the root stays as captured: the legs do the work
  rotate: false

constraints:
  - name: left-foot-plant
    effector: ltoes          # the END of ltoes: the tip of the toes
    chain: lfemur            # lfemur down to ltoes may move (lhipjoint has no channels)
    frames: "61-83"          # a quoted range; also 7, "1,5,10-20" or [1, "5-9"]
    pin: first               # first | mean
    blend: 4                 # ease in and out over 4 frames at each end of the range
    weight: 1.0
  - name: right-foot-plant
    effector: rtoes
    chain: rfemur
    frames: "15-41"
    pin: mean                # the mean position over the range
    blend: 4
