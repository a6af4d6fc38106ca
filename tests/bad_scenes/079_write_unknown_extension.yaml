# expect: node 'out': 'file': cannot tell the file format from the extension of 'out.xyz'
# at: 6:45
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: out.xyz}
