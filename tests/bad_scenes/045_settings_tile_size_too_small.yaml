# expect: tile_size must be between 8 and 4096, got 3
# at: 4:23
filmcomp: 1
settings: {tile_size: 3}
nodes: []
