# plant-and-lift-units.yaml - the commonest job in six lines: plant both
# feet over every stance and lift the left hand by 10 cm, on any clip of a
# skeleton that says its length unit (every CMU and HDM05 ASF does), with
# no frame number and no unit conversion written by hand.
#
#   units: cm           every length below is in centimetres, converted
#                       through the ASF's ":units length L" (one unit is
#                       1/L inches: CMU's 0.45 makes 10 cm = 1.7717 units);
#                       a value may carry its own unit too: [0, 4 in, 0]
#   chain: leg / arm    the chains named once, from the bone names: the leg
#                       from the thigh (lfemur, LeftUpLeg) down to the
#                       effector, the arm from the clavicle (lclavicle,
#                       LeftShoulder) down; `amcik check` prints the bones
#   frames: contacts    the frames where the effector is planted, found as
#                       `amcik contacts` finds them; each contact is pinned
#                       at its own first frame and eased in and out over
#                       `blend` frames.  `amcik contacts --format yaml`
#                       writes them out when you want to edit them.
#   contacts:           the thresholds of that search (here: every one
#                       auto, the default; height: 3 cm, speed: auto, ...)
#
# Check it, then run it:
#   amcik check -s SKEL.asf -c configs/plant-and-lift-units.yaml -m CLIP.amc
#   amcik solve -s SKEL.asf -m CLIP.amc -c configs/plant-and-lift-units.yaml -o OUT.amc
version: 1
units: cm
contacts: {height: auto, speed: auto, floor: auto, min_frames: 4}
constraints:
  - {name: left-foot, effector: ltoes, chain: leg, frames: contacts, pin: first, blend: 4}
  - {name: right-foot, effector: rtoes, chain: leg, frames: contacts, pin: first, blend: 4}
  - {name: left-hand, effector: lhand, chain: arm, offset: [0, 10, 0]}
