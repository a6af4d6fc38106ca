# expect: node 'blur': the depth input's data window
# at: 8:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: z, type: Read, file: depth_small.exr}
  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, depth: z, curve: {points: [[0, 0], [10, 9]]}}
  - {id: out, type: Write, in: blur, file: out.exr}
