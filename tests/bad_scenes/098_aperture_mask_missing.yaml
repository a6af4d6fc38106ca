# expect: node 'blur': 'aperture': cannot read aperture image 'no_such_mask.png': no such file
# at: 6:69
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 9, aperture: {image: no_such_mask.png}}
