# expect: unknown view 'Filmic' of display 'sRGB'
# at: 6:71
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: out, type: Write, in: c, file: out.png, display: sRGB, view: Filmic}
