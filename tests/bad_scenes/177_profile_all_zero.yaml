# expect: node 'blur': 'aperture': a profile's weights cannot all be 0
# at: 6:83
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: [[0, 0], [0.5, 0], [1, 0]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
