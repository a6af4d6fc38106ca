# A focus pull over four frames: the thin-lens camera of defocus_camera.yaml (135 mm, f/2, 36 mm
# sensor) racks focus from the festoon bulbs at 2.6 m (frame 1) through the car at 5 m and the
# checker sign at 9 m to the skyline at 60 m (frame 4): the foreground melts into bokeh while the
# city sharpens. Spread the keys over more frames for a slower pull: between keys the distance
# follows a monotone cubic, which never overshoots them.
# `filmcomp render examples/focus_pull.yaml` writes out/focus_pull.0001.exr ... 0004.exr; the plate
# is one still, decoded once for the four frames.
filmcomp: 1
settings: {frames: 1-4}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - id: blur
    type: Defocus
    in: film
    camera:
      focal_length_mm: 135
      fstop: 2
      sensor_width_mm: 36
      focus_distance: {keys: [[1, 2.6], [2, 5], [3, 9], [4, 60]], interpolation: smooth}
    aperture: {blades: 6, rotation: 15, roundness: 0.2}
    max_size: 120
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: exr, type: Write, in: back, file: out/focus_pull.####.exr}
