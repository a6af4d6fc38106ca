# expect: threads must be 0 (all cores) to 1024, got -2
# at: 4:21
filmcomp: 1
settings: {threads: -2}
nodes: []
