# error: 6:12: chain 'arm' of effector 'ltoes' finds no clavicle or upper arm (lclavicle, LeftShoulder, lhumerus, LeftArm) on the way from it to the root
version: 1
constraints:
  - name: foot
    effector: ltoes
    chain: arm
    frames: contacts
    pin: first
