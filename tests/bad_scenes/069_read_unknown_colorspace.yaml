# expect: node 'plate': 'colorspace': unknown colour space 'Kodachrome'
# at: 5:58
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr, colorspace: Kodachrome}
  - {id: out, type: Write, in: plate, file: out.exr}
