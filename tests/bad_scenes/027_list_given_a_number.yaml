# expect: node 'a': 'size': expected a list, got '12'
# at: 5:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: 12}
