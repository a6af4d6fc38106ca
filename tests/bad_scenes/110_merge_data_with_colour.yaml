# expect: A is in colour space 'linear' and B in 'raw'
# at: 8:5
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: matte, type: ColorSpace, in: c, to: raw}
  - {id: a, type: Constant, size: [8, 8]}
  - {id: comp, type: Merge, in: a, b: matte}
  - {id: out, type: Write, in: comp, file: out.exr}
