# error: 7:55: key frames must increase: frame 5 comes after frame 10
version: 1
constraints:
  - name: path
    effector: head
    chain: lowerback
    keys: [{frame: 10, position: [0, 20, 0]}, {frame: 5, position: [1, 20, 0]}]
