# error: 5:3: duplicate key 'damping' (first at line 4)
version: 1
solver:
  damping: 0.1
  damping: 0.2
