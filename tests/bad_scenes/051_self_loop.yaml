# expect: node 'a': cycle in the graph: a -> a
# at: 5:5
filmcomp: 1
nodes:
  - {id: a, type: Grade, in: a}
