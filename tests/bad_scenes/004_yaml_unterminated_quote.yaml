# expect: YAML syntax error: end of map flow not found
# at: 6:1
filmcomp: 1
nodes:
  - {id: "a, type: Checkerboard}
