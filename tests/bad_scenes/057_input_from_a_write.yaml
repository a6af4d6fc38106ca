# expect: node 'b': input 'in' names 'w', a Write node, which has no image output
# at: 7:30
filmcomp: 1
nodes:
  - {id: a, type: Checkerboard, size: [8, 8]}
  - {id: w, type: Write, in: a, file: out.exr}
  - {id: b, type: Grade, in: w}
