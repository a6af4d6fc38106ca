# expect: node 'a': 'size': expected a number, got '64'
# at: 5:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [64, "64"]}
