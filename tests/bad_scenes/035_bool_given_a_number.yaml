# expect: node 'b': 'reformat': expected true or false, got '2'
# at: 6:61
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Crop, in: a, box: [0, 0, 4, 4], reformat: 2}
