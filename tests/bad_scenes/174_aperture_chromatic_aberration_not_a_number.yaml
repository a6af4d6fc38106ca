# expect: node 'blur': expected a number, got 'wide'
# at: 6:96
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 12, aperture: {blades: 0, chromatic_aberration: wide}}
  - {id: out, type: Write, in: blur, file: out.exr}
