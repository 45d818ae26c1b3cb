# expect: the file is empty; expected a scenario mapping
# nothing but comments
