#!/usr/bin/env bash
# Whole-process renders of a 4096x2160 half EXR (RGB + Z, zip; scripts/make_bench_plate.py), the
# way a user waits for them, against oiiotool's copy of the same file, in one run:
#   scripts/bench_end_to_end.sh [RUNS]      (default 3; each figure is the median of RUNS)
# Renders (filmcomp render --quiet, 256 MiB cache, all cores):
#   copy     oiiotool plate.exr -o copy.exr (zip, as the plate)
#   rw       Read -> Write (zip)
#   film     Read -> ToFilmSpace (gamma 2.2) -> FromFilmSpace -> Write
#   defocus  the same with Defocus curve [[1, 0], [10, 128]] (exact, occlusion on) between them
# Prints wall, user CPU and peak RSS of each, then the issue-16 ratios with their goals:
#   rw / copy                      <= 1      Read -> Write no slower than oiiotool's copy
#   film / rw                      <= 1.15   the film-space round trip adds at most 15%
#   defocus / (Defocus + rw)       <= 1.3    Defocus node time = its CPU seconds (--stats) / cores
#   defocus peak RSS / bound       <= 1      bound = 3 float RGBA frames + the cache budget
# and the load average before and after (a loaded machine makes every figure worse).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${FILMCOMP_CLI:-$root/build/bin/filmcomp}"
[[ -x "$bin" ]] || "$root/scripts/build.sh" >/dev/null
runs="${1:-3}"
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "usage: scripts/bench_end_to_end.sh [RUNS]" >&2; exit 2; }
command -v oiiotool >/dev/null || { echo "bench_end_to_end.sh: oiiotool is not installed (openimageio-tools)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"

/usr/bin/python3 "$root/scripts/make_bench_plate.py" plate.exr --type half --compression zip
cache_mb=256
scene() {  # scene NAME NODES...: Read -> NODES -> Write
  local name="$1" previous=plate
  shift
  {
    echo "filmcomp: 1"
    echo "settings: {cache_mb: $cache_mb}"
    echo "nodes:"
    echo "  - {id: plate, type: Read, file: plate.exr}"
    local node
    for node in "$@"; do
      echo "  - {id: ${node%%:*}, in: $previous, ${node#*:}}"
      previous="${node%%:*}"
    done
    echo "  - {id: out, type: Write, in: $previous, file: $name.exr, compression: zip}"
  } >"$name.yaml"
}
scene rw
scene film "film:type: ToFilmSpace, curve: {gamma: 2.2}" "back:type: FromFilmSpace"
scene defocus "film:type: ToFilmSpace, curve: {gamma: 2.2}" \
  "blur:type: Defocus, curve: {points: [[1, 0], [10, 128]]}, quality: exact, occlusion: true" \
  "back:type: FromFilmSpace"

# measure NAME COMMAND...: one run; appends "wall user rss_kb" to NAME.times.
measure() {
  local name="$1"
  shift
  /usr/bin/time -f "%e %U %M" -o "$name.time" "$@" >/dev/null
  cat "$name.time" >>"$name.times"
}
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
# Interleaved, so that a change in the machine's load falls on every render alike.
for ((i = 0; i < runs; ++i)); do
  measure copy oiiotool plate.exr -o copy.exr
  measure rw "$bin" render rw.yaml --quiet
  measure film "$bin" render film.yaml --quiet
  measure defocus "$bin" render defocus.yaml --quiet --stats "defocus.$i.json"
done
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

/usr/bin/python3 - "$runs" "$cache_mb" "$(nproc)" "$load_before" "$load_after" <<'PY'
import json
import statistics
import sys

runs, cache_mb, cores = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
def median_of(name, column):
    rows = [line.split() for line in open(name + ".times")]
    return statistics.median(float(r[column]) for r in rows)
wall = {n: median_of(n, 0) for n in ("copy", "rw", "film", "defocus")}
user = {n: median_of(n, 1) for n in wall}
rss = {n: median_of(n, 2) / 1024 for n in wall}
defocus_cpu = statistics.median(json.load(open(f"defocus.{i}.json"))["nodes"]["blur"]["seconds"] for i in range(runs))
frame_mib = 4096 * 2160 * 4 * 4 / 2**20
bound = 3 * frame_mib + cache_mb
print(f"4096x2160 half EXR (RGB + Z, zip), {cores} cores, median of {runs} runs")
print(f"load average before {sys.argv[4]}, after {sys.argv[5]}")
print(f"{'render':<10}{'wall s':>9}{'user s':>9}{'peak RSS MiB':>14}")
for n in wall:
    print(f"{n:<10}{wall[n]:>9.2f}{user[n]:>9.2f}{rss[n]:>14.0f}")
print(f"Defocus node: {defocus_cpu:.2f} CPU s (--stats), {defocus_cpu / cores:.2f} s on {cores} cores")
rows = [
    ("rw / copy", wall["rw"] / wall["copy"], 1.0),
    ("film / rw", wall["film"] / wall["rw"], 1.15),
    ("defocus / (Defocus + rw)", wall["defocus"] / (defocus_cpu / cores + wall["rw"]), 1.3),
    (f"defocus RSS / {bound:.0f} MiB", rss["defocus"] / bound, 1.0),
]
print(f"{'ratio':<28}{'value':>7}{'goal':>8}")
for name, value, goal in rows:
    print(f"{name:<28}{value:>7.2f}{'<= ' + format(goal, 'g'):>8}  {'met' if value <= goal else 'not met'}")
PY
