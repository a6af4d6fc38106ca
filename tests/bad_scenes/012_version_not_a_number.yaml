# expect: unsupported scene format version "one"
# at: 3:11
filmcomp: one
nodes: []
