# expect: node 'plate': cannot read 'empty.exr': the file is empty
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: empty.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
