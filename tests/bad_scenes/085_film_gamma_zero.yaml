# expect: node 'film': 'curve': gamma must be a positive number
# at: 6:53
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 0}}
