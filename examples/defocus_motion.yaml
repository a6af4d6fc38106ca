# Defocus and motion blur together (docs/defocus_motion.md): a row of bright lamps close to the
# camera (1.2 m, far out of focus) passes a still wall of lights (30 m) at 160 px per frame.
# `joint` scatters every pixel through its aperture swept along its own motion during the
# shutter, as a camera exposes both at once; `chained` is Defocus then MotionBlur with the same
# vectors. Where the lamps' blur spreads over the still wall, the chained blur looks up the
# wall's vectors (zero) and leaves those halo edges unstreaked; the joint one streaks them with
# their lamps. Make the inputs with scripts/make_defocus_motion_plate.py.
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: defocus_motion_plate.exr}
  - {id: vec, type: Read, file: defocus_motion_vectors.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: joint, type: Defocus, in: film, vectors: vec, shutter: [-0.25, 0.25], antialias: true,
     curve: {points: [[1.2, 40], [4, 0], [30, 12]]}, aperture: {blades: 0}}
  - {id: defocused, type: Defocus, in: film, antialias: true,
     curve: {points: [[1.2, 40], [4, 0], [30, 12]]}, aperture: {blades: 0}}
  - {id: chained, type: MotionBlur, in: defocused, vectors: vec, shutter: [-0.25, 0.25]}
  - {id: joint_out, type: FromFilmSpace, in: joint}
  - {id: chained_out, type: FromFilmSpace, in: chained}
  - {id: joint_exr, type: Write, in: joint_out, file: out/defocus_motion_joint.exr}
  - {id: chained_exr, type: Write, in: chained_out, file: out/defocus_motion_chained.exr}
