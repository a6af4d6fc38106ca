# expect: node 'plate': cannot read 'truncated_header.exr'
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: truncated_header.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
