# expect: a scene file is a map with 'filmcomp', 'settings' and 'nodes'
# at: none
