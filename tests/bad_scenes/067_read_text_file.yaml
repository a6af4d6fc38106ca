# expect: node 'plate': cannot read 'text.exr': "text.exr" is not an OpenEXR file
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: text.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
