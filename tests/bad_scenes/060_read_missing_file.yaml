# expect: node 'plate': cannot read 'no_such_plate.exr': no such file
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: no_such_plate.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
