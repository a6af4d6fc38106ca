# expect: node 'blur': 'curve': depths must increase from point to point
# at: 6:67
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: blur, type: Defocus, in: plate, curve: {points: [[2, 0], [1, 5]]}}
