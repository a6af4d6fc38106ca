# expect: the image has no alpha channel A
# at: 7:62
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: rgb, type: Shuffle, in: c, channels: {R: R, G: G, B: B}}
  - {id: out, type: Write, in: rgb, file: out.png, channels: rgba}
