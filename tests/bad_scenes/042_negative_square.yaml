# expect: node 'a': 'square': must be at least 1 pixel
# at: 5:41
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: -8}
