# error: 3:1: invalid YAML: did not find expected key (while parsing a block mapping at line 2, column 1)
version: 1
- a
