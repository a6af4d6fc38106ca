# expect: node 'out': cannot write 'a_directory.exr': Is a directory
# at: 6:45
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: a_directory.exr}
