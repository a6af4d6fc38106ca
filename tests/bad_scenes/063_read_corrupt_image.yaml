# expect: node 'plate': cannot read 'corrupt.exr'
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: corrupt.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
