# demo-walk.yaml - the job `make demo` runs: the bundled walk
# (motions/walk.amc on motions/sample.asf) with both feet planted over their
# stance phases and both hands lifted.
#
# The sample walk was generated with a little foot sliding and some frames
# where the feet sink below the floor (tools/gen-sample.c), as captures do.
# Here each stance phase of a foot (found from the toe speed: under 0.05 units
# a frame, near the floor) becomes a pin that holds the toe where it touched
# down, eased in and out over 4 frames; a floor keeps the toes at y >= 0; the
# hands are lifted 1.5 units with the whole spine free to help.

version: 1

solver:
  method: sdls
  tolerance: 1.0e-4
  velocity_prior: 0.8        # consecutive frames choose alike (see amcik-script(5))
  max_jump: 4                # no channel steps more than 4 degrees beyond the source

constraints:
  - name: left-foot-planted
    effector: ltoes          # the END of ltoes: the tip of the toes
    chain: lfemur
    frames: ["2-41", "105-173", "237-305"]
    pin: first               # hold the toe where the stance began
    blend: 4
  - name: right-foot-planted
    effector: rtoes
    chain: rfemur
    frames: ["39-107", "171-239", "303-360"]
    pin: first
    blend: 4
  - name: left-toes-above-floor
    effector: ltoes
    chain: lfemur
    above: 0.0
  - name: right-toes-above-floor
    effector: rtoes
    chain: rfemur
    above: 0.0
  - name: left-hand-lifted
    effector: lhand
    chain: lowerback         # the spine, clavicle, shoulder, elbow and wrist
    offset: [0, 1.5, 0]
  - name: right-hand-lifted
    effector: rhand
    chain: lowerback
    offset: [0, 1.5, 0]
