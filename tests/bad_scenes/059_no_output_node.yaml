# expect: the scene has no output (Write) node to render
# at: none
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
