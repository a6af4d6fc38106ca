# expect: node 'blur': 'aperture': ApertureShape: the Bezier path has no area
# at: 6:61
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {bezier: [[-1, 0], [0, 0], [1, 0]]}}
