# expect: node 'blur': 'aperture': blades must be 0
# at: 6:70
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {blades: 2}}
