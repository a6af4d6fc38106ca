# The exposure-space ops chained with ordinary compositing: a CG element (a lit checker panel with
# alpha) is merged over the plate, then the composite goes through film space once, where Flare,
# Defocus and MotionBlur mix light one after the other, and back. Flare comes first, on the sharp
# lights: after a binary Defocus film.L holds the sum over each stain, not a pixel's luminance.
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: panel, type: Checkerboard, size: [1280, 720], square: 12, color_a: [0.9, 0.7, 0.2, 1], color_b: [3, 2.4, 1.4, 1]}
  - {id: element, type: Crop, in: panel, box: [860, 420, 1000, 520]}
  - {id: comp, type: Merge, in: element, b: plate, operation: over}
  - {id: depth, type: Shuffle, in: plate, channels: {Z: Z}}
  - {id: film, type: ToFilmSpace, in: comp, curve: {gamma: 2.2}}
  - {id: star, type: Flare, in: film, threshold: 20, streaks: 4, angle: 45, length: 50, gain: 0.05}
  - id: dof
    type: Defocus
    in: star
    depth: depth
    curve: {points: [[1.4, 40], [6, 8], [9, 0], [20, 12], [60, 28]]}
    aperture: {blades: 7, rotation: 10, roundness: 0.3}
  - {id: shake, type: MotionBlur, in: dof, length: 14, angle: 75}
  - {id: back, type: FromFilmSpace, in: shake}
  - {id: exr, type: Write, in: back, file: out/chain.exr}
  - {id: png, type: Write, in: back, file: out/chain.png}
