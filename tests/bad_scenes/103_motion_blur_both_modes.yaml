# expect: node 'm': 'vectors': give either length/angle or vectors, not both
# at: 7:62
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: v, type: Read, file: plate.exr}
  - {id: m, type: MotionBlur, in: plate, length: 5, vectors: v}
