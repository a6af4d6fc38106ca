# expect: node 'blur': 'aperture': colour: true takes the aperture image's R, G and B channels as its masks; it has no G, B
# at: 6:94
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {image: black_mask.exr, colour: true}}
  - {id: out, type: Write, in: blur, file: out.exr}
