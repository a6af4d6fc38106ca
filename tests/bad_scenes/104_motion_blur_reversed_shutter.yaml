# expect: node 'm': 'shutter': shutter is [open, close] in frames with open <= close
# at: 6:62
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: m, type: MotionBlur, in: plate, length: 5, shutter: [0.5, -0.5]}
