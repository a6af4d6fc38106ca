# expect: node 'g': the input has no R, G, B channels to grade
# at: 6:5
filmcomp: 1
nodes:
  - {id: z, type: Read, file: zonly.exr}
  - {id: g, type: Grade, in: z, gain: 2}
  - {id: out, type: Write, in: g, file: out.exr}
