# expect: empty node id
# at: 5:10
filmcomp: 1
nodes:
  - {id: '', type: Checkerboard}
