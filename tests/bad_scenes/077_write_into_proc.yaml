# expect: node 'out': cannot write '/proc/filmcomp-no-such-dir/out.exr': No such file or directory
# at: 6:5
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: out, type: Write, in: plate, file: /proc/filmcomp-no-such-dir/out.exr}
