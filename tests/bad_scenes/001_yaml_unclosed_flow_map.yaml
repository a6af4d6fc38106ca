# expect: YAML syntax error: illegal block entry
# at: 6:3
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [16, 16]
  - {id: b, type: Grade, in: a}
