# expect: node 'blur': 'aperture': cannot read aperture image 'no_such_mask.png': Invalid image file "no_such_mask.png": Could not open file "no_such_mask.png"
# at: 6:69
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {image: no_such_mask.png}}
