# expect: node 'b': input 'in' names unknown node 'ghost'
# at: 6:30
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Grade, in: ghost}
