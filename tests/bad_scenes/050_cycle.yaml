# expect: node 'a': cycle in the graph: a -> c -> b -> a
# at: 5:5
filmcomp: 1
nodes:
  - {id: a, type: Grade, in: c}
  - {id: b, type: Grade, in: a}
  - {id: c, type: Grade, in: b}
