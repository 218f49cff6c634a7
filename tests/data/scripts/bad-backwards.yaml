# error: 2:9: frame range '260-212' ends before it starts
frames: 260-212
version: 1
