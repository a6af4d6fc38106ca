# expect: node 'plate': cannot read '.': it is a directory, not an image file
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: .}
  - {id: out, type: Write, in: plate, file: out.exr}
