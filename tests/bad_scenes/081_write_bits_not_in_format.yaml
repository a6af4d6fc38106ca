# expect: node 'out': 'bits': EXR files hold bits float, half, not 8
# at: 6:60
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: out.exr, bits: 8}
