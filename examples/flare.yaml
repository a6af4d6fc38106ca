# Star filter: every light brighter than film.L 15 sends out six rays and a small glow. Rays are
# added in film space, so on the dark sky a ray has the colour of its lamp.
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: star, type: Flare, in: film, threshold: 15, streaks: 6, angle: 30, length: 60, falloff: 3, gain: 0.03,
     glow: {size: 15, gain: 0.05}}
  - {id: back, type: FromFilmSpace, in: star}
  - {id: exr, type: Write, in: back, file: out/flare.exr}
  - {id: png, type: Write, in: back, file: out/flare.png}
