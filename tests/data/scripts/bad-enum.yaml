# error: 4:11: 'method' must be one of pinv, dls, sdls, found 'newton'
version: 1
solver:
  method: newton
