# expect: 'display': unknown display 'P3' in the OpenColorIO config
# at: 6:51
filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [8, 8]}
  - {id: show, type: OCIODisplay, in: c, display: P3}
