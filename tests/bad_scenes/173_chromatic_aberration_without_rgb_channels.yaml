# expect: node 'blur': aperture: chromatic_aberration scatters R, G and B through their own stains: the input has no R, G and B channels to scatter
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: depth.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, chromatic_aberration: 0.2}}
  - {id: out, type: Write, in: blur, file: out.exr}
