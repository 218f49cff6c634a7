# error: 8:5: constraint 'reach' has two targets, 'position' and 'offset' (it may have only one)
version: 1
constraints:
  - name: reach
    effector: rhand
    chain: rclavicle
    position: [12.0, 18.5, -3.0]
    offset: [0, 1, 0]
