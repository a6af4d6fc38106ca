# expect: node 'm': 'shutter': shutter times are within +-1000 frames of the frame
# at: 6:62
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: m, type: MotionBlur, in: plate, length: 5, shutter: [-1e300, 1e300]}
