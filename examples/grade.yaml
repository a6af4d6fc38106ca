# Plain compositing, no defocus: read the plate, grade it (a warmer, slightly brighter night with
# lifted blacks), convert it to ACEScg for the next package, and write a viewable sRGB PNG beside
# it. The EXR holds ACEScg pixels and says so (its colorSpace attribute and chromaticities); the
# Z channel passes through every node into it. The PNG gets R, G, B in the config's
# display-referred space: what `colorspace: auto` and `channels` default to for a PNG.
filmcomp: 1
settings: {tile_size: 128, threads: 0}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: grade, type: Grade, in: plate, gain: [1.35, 1.15, 0.95], offset: 0.002, gamma: 1.1}
  - {id: acescg, type: ColorSpace, in: grade, to: ACEScg}
  - {id: exr, type: Write, in: acescg, file: out/grade_acescg.exr}
  - {id: png, type: Write, in: grade, file: out/grade.png}
