# expect: node 'a': 'size': width and height must be whole numbers from 1 to 65536
# at: 5:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [64.5, 16]}
