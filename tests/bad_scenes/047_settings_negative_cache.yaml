# expect: cache_mb must be between 0 and
# at: 4:22
filmcomp: 1
settings: {cache_mb: -1}
nodes: []
