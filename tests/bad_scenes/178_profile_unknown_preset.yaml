# expect: node 'blur': 'aperture': unknown profile 'bubble' (flat, rim, soft or [[r, w], ...])
# at: 6:83
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, profile: bubble}}
  - {id: out, type: Write, in: blur, file: out.exr}
