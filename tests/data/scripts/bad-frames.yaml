# error: 7:19: expected a frame number or range like '10-20', found 'x'
version: 1
constraints:
  - name: a
    effector: lfoot
    chain: lfemur
    frames: "1-5, x"
    pin: first
