# expect: node 'a': 'size': expected finite numbers
# at: 5:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [.nan, 10]}
