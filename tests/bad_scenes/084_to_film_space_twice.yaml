# expect: node 'f2': the input is already in film space
# at: 7:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: f1, type: ToFilmSpace, in: plate}
  - {id: f2, type: ToFilmSpace, in: f1}
  - {id: out, type: Write, in: f2, file: out.exr}
