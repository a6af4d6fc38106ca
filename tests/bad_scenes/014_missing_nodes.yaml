# expect: missing 'nodes' (the list of nodes)
# at: 3:1
filmcomp: 1
settings: {threads: 1}
