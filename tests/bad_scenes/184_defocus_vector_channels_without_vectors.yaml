# expect: X
# at: 0:0
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 8, vector_channels: [u, v]}
  - {id: out, type: Write, in: blur, file: out.exr}
