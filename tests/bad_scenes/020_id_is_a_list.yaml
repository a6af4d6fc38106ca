# expect: 'id': expected a string, got a list
# at: 5:10
filmcomp: 1
nodes:
  - {id: [a, b], type: Checkerboard}
