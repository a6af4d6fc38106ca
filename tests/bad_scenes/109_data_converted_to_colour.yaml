# expect: 'raw' is a data colour space
# at: 7:49
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: matte, type: ColorSpace, in: c, to: raw}
  - {id: look, type: ColorSpace, in: matte, to: sRGB}
  - {id: out, type: Write, in: look, file: out.png}
