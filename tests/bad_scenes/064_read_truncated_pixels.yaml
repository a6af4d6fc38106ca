# expect: node 'plate': cannot read 'truncated.exr': Failed OpenEXR read
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: truncated.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
