# expect: node 'blur': 'aperture': a profile's weights w must be finite and >= 0, got -0.5
# at: 6:92
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: [[0, 1], [1, -0.5]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
