# expect: TODO
# at: TODO
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: [[0.2, 1], [1, 1]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
