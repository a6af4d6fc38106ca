# expect: node 'out': cannot write 'out.png': PNG needs colour channels
# at: 6:5
filmcomp: 1
nodes:
  - {id: z, type: Read, file: zonly.exr}
  - {id: out, type: Write, in: z, file: out.png}
