# The smallest valid script: every default.
version: 1
