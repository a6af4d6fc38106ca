# expect: duplicate key 'square'
# at: 5:44
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: 4, square: 8}
