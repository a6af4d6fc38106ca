# expect: missing 'filmcomp' (the format version, e.g. 'filmcomp: 1')
# at: 3:1
nodes:
  - {id: a, type: Checkerboard}
