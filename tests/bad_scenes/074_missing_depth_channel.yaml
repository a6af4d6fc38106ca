# expect: node 'blur': curve/camera given but the input has no channel 'Z' (it has R, G, B, film.L): connect depth:
# at: 7:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, curve: {points: [[0, 0], [10, 9]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
