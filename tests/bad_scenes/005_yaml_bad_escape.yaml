# expect: YAML syntax error: unknown escape character: q
# at: 5:14
filmcomp: 1
nodes:
  - {id: "a\q", type: Checkerboard}
