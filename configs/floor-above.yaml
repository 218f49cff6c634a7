# floor-above.yaml - the `above` target: keep an effector at or above a
# height, touching it only on frames where the source goes below.  Written
# for the CMU 31-bone skeleton; fits any motion (frames: all).

version: 1

frames: all

root:
  translate: [y]             # the pelvis may rise, so a toe can clear the floor
                             # without folding the knee; any of x, y, z, or true
  rotate: false

constraints:
  - name: left-toes-above-floor
    effector: ltoes
    chain: lfemur
    above: 0.0               # the floor height (y, length units)
    weight: 2.0              # the floor matters more than staying close to the source
  - name: right-toes-above-floor
    effector: rtoes
    chain: [rfemur, rtibia, rfoot, rtoes]   # a chain may also list its bones exactly
    above: 0.0
    weight: 2.0
