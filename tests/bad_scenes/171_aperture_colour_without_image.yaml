# expect: node 'blur': 'aperture': colour: true needs an image (its R, G and B channels are the masks)
# at: 6:82
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 6, colour: true}}
  - {id: out, type: Write, in: blur, file: out.exr}
