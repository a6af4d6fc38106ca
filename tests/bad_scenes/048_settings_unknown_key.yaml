# expect: unknown key 'tiles' in settings
# at: 4:19
filmcomp: 1
settings: {tiles: 64}
nodes: []
