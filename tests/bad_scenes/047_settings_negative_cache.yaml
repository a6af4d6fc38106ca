# expect: cache_mb must not be negative
# at: 4:22
filmcomp: 1
settings: {cache_mb: -1}
nodes: []
