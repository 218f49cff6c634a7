# error: 4:5: constraint 'a' needs a target: one of pin, position, offset, keys, above
version: 1
constraints:
  - name: a
    effector: lfoot
    chain: lfemur
