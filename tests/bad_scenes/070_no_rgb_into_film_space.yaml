# expect: node 'film': the input has no R, G, B channels
# at: 6:5
filmcomp: 1
nodes:
  - {id: z, type: Read, file: zonly.exr}
  - {id: film, type: ToFilmSpace, in: z}
  - {id: out, type: Write, in: film, file: out.exr}
