# expect: node 'a': 'square': expected a whole number, got 'big'
# at: 5:41
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, square: big}
