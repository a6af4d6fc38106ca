# expect: unsupported scene format version 2
# at: 3:11
filmcomp: 2
nodes: []
