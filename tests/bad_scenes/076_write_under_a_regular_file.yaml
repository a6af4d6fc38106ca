# expect: node 'out': cannot write 'notes.txt/out.exr': Not a directory
# at: 6:45
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: notes.txt/out.exr}
