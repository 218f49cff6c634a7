# error: 7:13: 'offset' must be a list of 3 numbers, found a list of 2 items
version: 1
constraints:
  - name: lift
    effector: lhand
    chain: lclavicle
    offset: [0, 2]
