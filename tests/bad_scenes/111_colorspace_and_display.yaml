# expect: colorspace and display/view both choose what the file holds
# at: 6:62
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: out, type: Write, in: c, file: out.png, colorspace: sRGB, display: sRGB}
