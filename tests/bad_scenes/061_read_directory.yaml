# expect: node 'plate': cannot read 'a_directory.exr': it is a directory, not an image file
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: a_directory.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
