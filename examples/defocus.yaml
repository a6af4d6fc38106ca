# The default demo: depth-driven photographic defocus of the night-city plate (paper sections 4-5).
# The plate's Z channel (metres) goes through an artist curve to a stain diameter in pixels: sharp
# at the checker sign 9 m away, up to 60 px in front (festoon lights, bollard) and 42 px on the
# skyline. Film space (gamma 2.2, luminance-weighted) makes the bright lights swallow the dark
# around them; the 6-blade, slightly rounded aperture gives the lights their hexagonal shape.
# Make the plate first: /usr/bin/python3 scripts/make_example_plate.py
filmcomp: 1
settings: {tile_size: 128, threads: 0}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - id: blur
    type: Defocus
    in: film
    curve: {points: [[1.4, 60], [3, 36], [6, 12], [9, 0], [12, 6], [20, 18], [35, 30], [60, 42]]}
    aperture: {blades: 6, rotation: 15, roundness: 0.2}
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: exr, type: Write, in: back, file: out/defocus.exr}
  - {id: png, type: Write, in: back, file: out/defocus.png, colorspace: auto}
