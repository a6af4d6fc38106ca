# expect: node 'blur': 'aperture': Bezier points lie in the unit square [-1, 1]^2
# at: 6:71
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {bezier: [[2, 0], [0, 1], [-1, 0]]}}
