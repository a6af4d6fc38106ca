# expect: node 'film': 'luminance': weights must be non-negative and not all zero
# at: 6:57
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, luminance: [0.5, 0.6, -0.1]}
