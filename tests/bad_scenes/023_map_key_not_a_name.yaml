# expect: map keys must be plain names
# at: 5:33
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, [1, 2]: 3}
