# expect: duplicate node id 'a'
# at: 6:5
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard}
  - {id: a, type: Constant}
