# expect: node 'plate': cannot read 'huge_window.exr'
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: huge_window.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
