# expect: node 'b': 'in': expected a node id, got a list
# at: 6:30
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Grade, in: [a, a]}
