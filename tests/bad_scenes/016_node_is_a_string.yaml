# expect: each node is a map with 'id' and 'type'
# at: 5:5
filmcomp: 1
nodes:
  - a Checkerboard please
