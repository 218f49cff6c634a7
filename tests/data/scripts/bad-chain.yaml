# error: 6:12: chain bone 'rfemur' does not lead to effector 'lfoot'
version: 1
constraints:
  - name: a
    effector: lfoot
    chain: rfemur
    pin: first
