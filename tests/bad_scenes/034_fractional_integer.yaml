# expect: node 'a': 'square': expected a whole number, got '2.5'
# at: 5:41
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: 2.5}
