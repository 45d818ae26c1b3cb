# expect: expected a mapping, got a string
# a bare word
scenario
