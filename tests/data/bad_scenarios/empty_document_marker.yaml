# expect: the file is empty; expected a scenario mapping
# a document marker and nothing in it
---
...
