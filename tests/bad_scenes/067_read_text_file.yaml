# expect: node 'plate': cannot read 'text.exr': not a file format filmcomp reads (EXR, TIFF, PNG, JPEG, DPX, Radiance HDR, SGI; others can be converted with oiiotool)
# at: 5:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: text.exr}
  - {id: out, type: Write, in: plate, file: out.exr}
