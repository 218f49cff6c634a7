# error: 3:1: the script is empty
# nothing but comments
