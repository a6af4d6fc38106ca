# expect: node 'b': 'gain': expected finite numbers
# at: 6:39
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: b, type: Grade, in: a, gain: .inf}
