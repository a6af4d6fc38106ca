# expect: node 'a': 'square': must be at least 1 px, got -8
# at: 5:41
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: -8}
