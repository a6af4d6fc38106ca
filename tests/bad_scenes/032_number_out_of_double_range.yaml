# expect: node 'a': 'square': expected a whole number, got '1e400'
# at: 5:41
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: 1e400}
