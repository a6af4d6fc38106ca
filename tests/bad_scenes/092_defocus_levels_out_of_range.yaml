# expect: node 'blur': 'levels': must be from 2 to 4096
# at: 6:59
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 5, levels: 1}
