# expect: node 'f': 'streaks': must be from 0 to 64
# at: 6:46
filmcomp: 1
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: f, type: Flare, in: plate, streaks: 1000}
