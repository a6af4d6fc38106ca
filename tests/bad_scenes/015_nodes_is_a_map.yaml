# expect: 'nodes': expected a list of nodes, got a map
# at: 4:8
filmcomp: 1
nodes: {a: {type: Checkerboard}}
