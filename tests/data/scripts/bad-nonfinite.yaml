# error: 4:14: 'tolerance' must be a finite number, found '1e999'
version: 1
solver:
  tolerance: 1e999
