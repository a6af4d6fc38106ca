# expect: node 'b': 'box': pixel coordinates must lie within
# at: 6:37
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Crop, in: a, box: [0, 0, 1e12, 8]}
