# expect: node 'm': the vectors input has no channel 'u' (it has R, G, B): vector_channels names
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: m, type: MotionBlur, in: plate, vectors: plate}
  - {id: out, type: Write, in: m, file: out.exr}
