# expect: node 'a': unknown key 'squares' for Checkerboard
# at: 7:14
filmcomp: 1
nodes:
  - id: a
    type: Checkerboard
    squares: 4
