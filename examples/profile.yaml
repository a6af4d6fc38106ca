# The brightness profile of the stain (issue 15): the same 64 px blur of the night-city plate
# through one circular aperture, anti-aliased, with three profiles. `flat`: every point of the
# bokeh equally bright (the paper's stain, the default). `rim`: a lens with spherical aberration
# (behind its focus) piles the light at the rim, the "soap bubble". `soft`: the other side of
# the focus, or an apodised lens: a bright centre fading to a dim edge.
filmcomp: 1
settings: {tile_size: 128, threads: 0}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: flat, type: Defocus, in: film, size: 64, antialias: true, aperture: {blades: 0}}
  - {id: rim, type: Defocus, in: film, size: 64, antialias: true, aperture: {blades: 0, profile: rim}}
  - {id: soft, type: Defocus, in: film, size: 64, antialias: true, aperture: {blades: 0, profile: soft}}
  - {id: flat_back, type: FromFilmSpace, in: flat}
  - {id: rim_back, type: FromFilmSpace, in: rim}
  - {id: soft_back, type: FromFilmSpace, in: soft}
  - {id: flat_exr, type: Write, in: flat_back, file: out/profile_flat.exr}
  - {id: rim_exr, type: Write, in: rim_back, file: out/profile_rim.exr}
  - {id: soft_exr, type: Write, in: soft_back, file: out/profile_soft.exr}
