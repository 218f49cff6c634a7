# error: 3:9: aliases are not supported
version: 1
solver: *defaults
