# head-path-keys.yaml - the `keys` target: the head follows a path through
# key positions, interpolated between key frames.  Written for the CMU
# 31-bone skeleton; the keys are where the head of the CMU subject-a walk is
# on those frames (it walks toward +z), so between keys the head follows a
# smooth path instead of its captured one.  Key frames must increase and lie
# inside the motion (this one needs at least 115 frames).  Positions are
# world coordinates in the skeleton's length units, y up.

version: 1

constraints:
  - name: path
    effector: head
    chain: lowerback         # the spine and neck may move: lowerback up to head
    frames: "1-115"          # the span of the keys
    keys:                    # {frame, position} pairs, frames strictly increasing
      - {frame: 1, position: [9.5, 28.2, -33.5]}
      - {frame: 20, position: [8.9, 27.0, -27.1]}
      - {frame: 39, position: [8.8, 28.5, -20.6]}
      - {frame: 58, position: [8.9, 28.2, -13.7]}
      - {frame: 77, position: [9.1, 28.1, -6.7]}
      - {frame: 96, position: [8.8, 29.4, 0.5]}
      - {frame: 115, position: [8.4, 27.8, 8.1]}
    interpolation: smooth    # linear (default) | smooth; only with keys
