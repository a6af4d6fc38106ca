# expect: unknown key 'nodez' in the scene
# at: 4:8
filmcomp: 1
nodez: []
