# error: 3:1: multiple documents are not supported (a script is one document)
version: 1
---
version: 1
