# error: 4:3: unknown key 'tolerence' in 'solver' (did you mean 'tolerance'?)
version: 1
solver:
  tolerence: 1.0e-3
