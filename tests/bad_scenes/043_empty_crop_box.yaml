# expect: node 'b': 'box': is empty
# at: 6:37
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Crop, in: a, box: [4, 4, 2, 8]}
