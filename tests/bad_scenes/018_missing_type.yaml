# expect: missing 'type' for this node
# at: 5:5
filmcomp: 1
nodes:
  - {id: a}
