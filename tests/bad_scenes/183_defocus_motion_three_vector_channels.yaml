# expect: node 'blur': 'vector_channels': expected two channel names [u, v]
# at: 6:84
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 8, vectors: plate, vector_channels: [R, G, B]}
  - {id: out, type: Write, in: blur, file: out.exr}
