# expect: node 'blur': 'size': must be from 0 to 2048 px, got -3
# at: 6:48
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: -3}
