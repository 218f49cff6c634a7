# error: 2:1: the script has no 'version' (add 'version: 1')
solver:
  method: dls
