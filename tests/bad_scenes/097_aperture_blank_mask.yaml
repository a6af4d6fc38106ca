# expect: node 'blur': 'aperture': ApertureShape: the mask is empty
# at: 6:61
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {image: black_mask.exr}}
