# expect: node 'film': 'curve': curve points must increase strictly in x and y
# at: 6:53
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {points: [[0, 0], [0.5, 0.6], [0.4, 0.7], [1, 1]]}}
