# expect: node 'a': 'size': expected [width, height]
# at: 5:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [64, 16, 3]}
