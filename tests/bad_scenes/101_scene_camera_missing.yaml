# expect: node 'blur': camera: scene, but the scene has no settings.camera
# at: 7:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, depth: z, camera: scene}
  - {id: z, type: Read, file: depth.exr}
  - {id: out, type: Write, in: blur, file: out.exr}
