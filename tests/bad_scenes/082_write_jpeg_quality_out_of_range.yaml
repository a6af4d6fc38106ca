# expect: node 'out': 'quality': must be from 1 to 100, got 500
# at: 6:63
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: out.jpg, quality: 500}
