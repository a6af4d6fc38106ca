# expect: missing 'id' for this node
# at: 5:5
filmcomp: 1
nodes:
  - {type: Checkerboard}
