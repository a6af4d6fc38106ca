# Motion blur in film space: the whole plate slides 48 px to the right during the shutter (a
# camera pan), so every light becomes a bright streak that swallows the dark street around it,
# the way a long exposure records light. The shutter comes from the scene camera.
filmcomp: 1
settings: {camera: {shutter: [-0.25, 0.25]}}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: pan, type: MotionBlur, in: film, length: 48, angle: 8, camera: scene}
  - {id: back, type: FromFilmSpace, in: pan}
  - {id: exr, type: Write, in: back, file: out/motion_blur.exr}
  - {id: png, type: Write, in: back, file: out/motion_blur.png}
