# Per-colour stains (issue 15): the same 40 px constant blur of the night-city plate, each colour
# scattered through its own stain. `circle`: a plain circular iris, for comparison.
# `chromatic`: chromatic aberration of the stain, R's stain 1.15 x and B's 0.85 x G's diameter,
# so every bokeh gets a red outer rim and a bluish-white core (a negative amount swaps them).
# `tricolour`: a colour aperture image (examples/colour_aperture.png, from
# scripts/make_colour_aperture.py), three filters each passing its colour through its own disc,
# so a light splits into offset red, green and blue discs, white where they overlap.
# `tricolour_chromatic`: both at once.
filmcomp: 1
settings: {tile_size: 128, threads: 0}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: circle, type: Defocus, in: film, size: 40, aperture: {blades: 0}}
  - {id: chromatic, type: Defocus, in: film, size: 40, aperture: {blades: 0, chromatic_aberration: 0.15}}
  - {id: tricolour, type: Defocus, in: film, size: 40, aperture: {image: colour_aperture.png, colour: true}}
  - {id: tricolour_chromatic, type: Defocus, in: film, size: 40,
     aperture: {image: colour_aperture.png, colour: true, chromatic_aberration: 0.15}}
  - {id: circle_back, type: FromFilmSpace, in: circle}
  - {id: chromatic_back, type: FromFilmSpace, in: chromatic}
  - {id: tricolour_back, type: FromFilmSpace, in: tricolour}
  - {id: tricolour_chromatic_back, type: FromFilmSpace, in: tricolour_chromatic}
  - {id: circle_exr, type: Write, in: circle_back, file: out/chromatic_circle.exr}
  - {id: chromatic_exr, type: Write, in: chromatic_back, file: out/chromatic_chromatic.exr}
  - {id: tricolour_exr, type: Write, in: tricolour_back, file: out/chromatic_tricolour.exr}
  - {id: tricolour_chromatic_exr, type: Write, in: tricolour_chromatic_back, file: out/chromatic_tricolour_chromatic.exr}
