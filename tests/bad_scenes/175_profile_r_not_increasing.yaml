# expect: node 'blur': 'aperture': a profile's r must increase from point to point, got 0.4 after 0.6
# at: 6:104
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: [[0, 1], [0.6, 0.5], [0.4, 0.8], [1, 1]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
