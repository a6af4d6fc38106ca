# expect: node 'blur': the vectors input has no channel 'u' (it has Z): vector_channels names the two holding the motion
# at: 7:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: depth, type: Read, file: depth.exr}
  - {id: blur, type: Defocus, in: plate, depth: depth, curve: {points: [[1, 0], [16, 9]]}, vectors: depth}
  - {id: out, type: Write, in: blur, file: out.exr}
