# expect: YAML syntax error: illegal map value
# at: 6:10
filmcomp: 1
nodes:
  - id: a
     type: Checkerboard
