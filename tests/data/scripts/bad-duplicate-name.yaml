# error: 8:11: duplicate constraint name 'foot' (first at line 4)
version: 1
constraints:
  - name: foot
    effector: lfoot
    chain: lfemur
    pin: first
  - name: foot
    effector: rfoot
    chain: rfemur
    pin: first
