# error: 4:19: 'max_iterations' must be an integer, found '1.5'
version: 1
solver:
  max_iterations: 1.5
