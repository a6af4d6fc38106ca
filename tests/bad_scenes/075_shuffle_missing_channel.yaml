# expect: node 's': channel 'B': the input has no channel 'Q'
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: s, type: Shuffle, in: plate, channels: {R: R, G: G, B: Q}}
  - {id: out, type: Write, in: s, file: out.exr}
