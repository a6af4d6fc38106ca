# expect: node 'a': unknown node type 'Blurr'
# at: 5:5
filmcomp: 1
nodes:
  - {id: a, type: Blurr}
