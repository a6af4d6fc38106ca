# expect: node 'blur': 'aperture': a profile's first point is at r = 0 (the centre), got 0.2
# at: 6:84
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: [[0.2, 1], [1, 1]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
