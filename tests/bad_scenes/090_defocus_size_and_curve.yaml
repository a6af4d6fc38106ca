# expect: node 'blur': 'size': size is the constant diameter used without depth; with depth give curve or camera
# at: 6:48
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, size: 5, curve: {points: [[0, 0], [1, 5]]}}
