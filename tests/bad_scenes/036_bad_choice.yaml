# expect: node 'b': 'operation': expected one of over, plus, multiply, got 'divide'
# at: 6:50
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Merge, in: a, b: a, operation: divide}
