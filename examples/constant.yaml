# A constant blur, the case of the paper's Figure 8 (no depth map): every pixel of the plate
# scatters through the same 24 px, 6-blade stain, whatever its depth. Lights swallow the dark
# around them the same way everywhere; the checker sign is blurred like the rest.
filmcomp: 1
settings: {tile_size: 128, threads: 0}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: blur, type: Defocus, in: film, size: 24, aperture: {blades: 6, rotation: 15, roundness: 0.2}}
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: exr, type: Write, in: back, file: out/constant.exr}
  - {id: png, type: Write, in: back, file: out/constant.png}
