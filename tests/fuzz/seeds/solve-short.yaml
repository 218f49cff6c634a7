version: 1
solver: {method: sdls, tolerance: 1.0e-4, coherence: 2, coherence_passes: 2}
frames: "1-2"
root: {translate: [y], rotate: false}
constraints:
  - {name: lpin, effector: ltoes, chain: lfemur, frames: "1-2", pin: first, blend: 1}
  - {name: reach, effector: rhand, chain: [rhumerus, rclavicle], position: [12, 18, -3]}
  - {name: path, effector: head, chain: lowerback, keys: [{frame: 1, position: [0, 20, 0]}, {frame: 2, position: [1, 20, 0]}], interpolation: smooth}
  - {name: floor, effector: rtoes, chain: root, above: 0, weight: 2}
