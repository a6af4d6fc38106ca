# expect: YAML syntax error: illegal block entry
# at: 5:2
filmcomp: 1
nodes:
	- {id: a, type: Checkerboard}
