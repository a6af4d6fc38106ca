# expect: node 'a': 'color': expected a number, got '1.2.3'
# at: 5:36
filmcomp: 1
nodes:
  - {id: a, type: Constant, color: [0.5, 0.5, 1.2.3]}
