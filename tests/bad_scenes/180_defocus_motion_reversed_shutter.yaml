# expect: node 'blur': 'shutter': shutter is [open, close] in frames with open <= close
# at: 6:101
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 8, vectors: plate, vector_channels: [R, G], shutter: [0.5, 0]}
  - {id: out, type: Write, in: blur, file: out.exr}
