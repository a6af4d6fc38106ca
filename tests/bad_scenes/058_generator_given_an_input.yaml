# expect: node 'b': unknown key 'in' for Constant
# at: 6:33
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Constant, in: a}
