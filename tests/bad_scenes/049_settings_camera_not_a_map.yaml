# expect: 'camera': expected a map
# at: 4:20
filmcomp: 1
settings: {camera: canon}
nodes: []
