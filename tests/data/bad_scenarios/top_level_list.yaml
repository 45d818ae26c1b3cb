# expect: expected a mapping, got a list
# the scenario is a list of keys instead of a mapping
- name: bad
- duration_s: 6.0
