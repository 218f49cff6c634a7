# error: 5:15: bone 'lfemor' is not in the skeleton (did you mean 'lfemur'?)
version: 1
constraints:
  - name: a
    effector: lfemor
    chain: lfemur
    pin: first
