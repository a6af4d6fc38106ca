# expect: node 'a': 'size': width and height must be whole numbers from 1 to 65536
# at: 5:35
filmcomp: 1
nodes:
  - {id: a, type: Constant, size: [100000, 100000]}
