# expect: node 'blur': 'vector_channels': vector_channels needs vectors (the motion to sweep the stains along)
# at: 6:68
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 8, vector_channels: [u, v]}
  - {id: out, type: Write, in: blur, file: out.exr}
