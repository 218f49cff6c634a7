# error: 9:16: unknown key 'sped' in 'contacts' (did you mean 'speed'?)
version: 1
units: cm
constraints:
  - name: foot
    effector: ltoes
    chain: leg
    frames: contacts
    contacts: {sped: 2}
    pin: first
