# expect: node 'blur': 'aperture': chromatic_aberration (R's stain 1 + a, B's 1 - a times G's) must be in [-0.5, 0.5], got 0.75
# at: 6:96
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, chromatic_aberration: 0.75}}
  - {id: out, type: Write, in: blur, file: out.exr}
