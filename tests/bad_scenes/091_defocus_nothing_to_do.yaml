# expect: node 'blur': needs size
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate}
