# expect: node 'blur': 'shutter': shutter needs vectors (the motion to sweep the stains along)
# at: 6:60
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 8, shutter: [0, 0.5]}
  - {id: out, type: Write, in: blur, file: out.exr}
