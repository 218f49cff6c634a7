# lift-offset.yaml - the `offset` target: move an effector by a fixed amount
# from wherever the source motion has it, every frame.  Written for the CMU
# 31-bone skeleton; fits any motion (frames: all).

version: 1

constraints:
  - name: lift
    effector: lhand
    chain: lclavicle
    offset: [0, 1.0, 0]      # world axes, length units: 1 up (about 5.6 cm in CMU units)
    # frames left out: the script's default, all
