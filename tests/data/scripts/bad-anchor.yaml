# error: 3:9: anchors are not supported
version: 1
frames: &f all
