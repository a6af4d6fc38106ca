# expect: node 'b': missing required key 'in' for Grade
# at: 6:5
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Grade, gain: 2}
