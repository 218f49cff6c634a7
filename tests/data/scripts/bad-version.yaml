# error: 2:10: unsupported version 3 (this program reads version 1)
version: 3
