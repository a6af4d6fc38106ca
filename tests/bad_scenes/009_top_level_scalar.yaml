# expect: a scene file is a map with 'filmcomp', 'settings' and 'nodes'
# at: 3:1
just some words
