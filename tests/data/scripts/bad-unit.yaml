# error: 7:20: unknown unit 'cn' (did you mean 'cm'?): a length takes m, cm, mm or in
version: 1
constraints:
  - name: lift
    effector: lhand
    chain: arm
    offset: [0, 10 cn, 0]
