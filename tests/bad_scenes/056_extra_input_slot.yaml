# expect: node 'b': unknown key 'b' for Grade
# at: 6:36
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Grade, in: a, b: a}
