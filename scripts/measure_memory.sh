#!/usr/bin/env bash
# Peak memory of a 4096x2160 Read -> ToFilmSpace -> Defocus (stains up to 128 px) ->
# FromFilmSpace -> Write render, against the size of one float RGBA frame and the cache budget.
#   scripts/measure_memory.sh [CACHE_MB]      (default 256)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build/bin/filmcomp"
[[ -x "$bin" ]] || "$root/scripts/build.sh" >/dev/null
cache_mb="${1:-256}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

/usr/bin/python3 "$root/scripts/make_bench_plate.py" "$work/plate.exr"

cat >"$work/scene.yaml" <<SCENE
filmcomp: 1
settings: {cache_mb: $cache_mb}
nodes:
  - {id: plate, type: Read, file: plate.exr}
  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, curve: {points: [[1, 0], [10, 128]]}}
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: out, type: Write, in: back, file: out.exr, compression: none}
SCENE

/usr/bin/time -v "$bin" render "$work/scene.yaml" --quiet --stats "$work/stats.json" 2>"$work/time.txt"
peak_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/time.txt")
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/time.txt")
frame_mb=$((4096 * 2160 * 4 * 4 / 1024 / 1024))
blur_s=$(/usr/bin/python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['nodes']['blur']['seconds'], 2))" "$work/stats.json")
echo "peak RSS: $((peak_kb / 1024)) MiB; one float RGBA frame: $frame_mb MiB; cache budget: $cache_mb MiB"
echo "limit (3 frames + budget): $((3 * frame_mb + cache_mb)) MiB; wall: $wall; Defocus CPU seconds (all threads): $blur_s"
