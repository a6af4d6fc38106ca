# expect: node 'back': the input is not in film space
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: back, type: FromFilmSpace, in: plate}
  - {id: out, type: Write, in: back, file: out.exr}
