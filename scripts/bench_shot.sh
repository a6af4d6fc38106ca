#!/usr/bin/env bash
# Frames per second of a shot rendered by one process against the same frames rendered by a loop
# of single-frame processes (the workaround before shots existed), measured in one run.
#   scripts/bench_shot.sh [FRAMES] [THREADS]      (default 100 frames, all cores)
# The shot: examples/plate.exr (1280x720, RGB + Z) as a FRAMES-frame sequence -> ToFilmSpace ->
# Defocus with a keyframed focus pull -> FromFilmSpace -> Write, zip EXR. Both ways must write
# the same bytes; the script says so or fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${FILMCOMP_CLI:-$root/build/bin/filmcomp}"
[[ -x "$bin" ]] || "$root/scripts/build.sh" >/dev/null
frames="${1:-100}"
threads="${2:-0}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

mkdir -p "$work/plates" "$work/shot" "$work/loop"
for ((f = 1; f <= frames; ++f)); do cp "$root/examples/plate.exr" "$(printf '%s/plates/plate.%04d.exr' "$work" "$f")"; done

cat >"$work/shot.yaml" <<SCENE
filmcomp: 1
settings: {frames: 1-$frames, threads: $threads}
nodes:
  - {id: plate, type: Read, file: plates/plate.####.exr}
  - {id: film, type: ToFilmSpace, in: plate}
  - id: blur
    type: Defocus
    in: film
    camera: {focal_length_mm: 35, fstop: 2.8, sensor_width_mm: 36,
             focus_distance: {keys: [[1, 3], [$frames, 12]], interpolation: smooth}}
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: out, type: Write, in: back, file: "\${OUT}/comp.####.exr"}
SCENE

seconds() { date +%s.%N; }
load="$(cut -d' ' -f1-3 /proc/loadavg)"

start="$(seconds)"
"$bin" render "$work/shot.yaml" --var OUT="$work/shot" --quiet
shot="$(awk -v a="$start" -v b="$(seconds)" 'BEGIN { print b - a }')"

start="$(seconds)"
for ((f = 1; f <= frames; ++f)); do "$bin" render "$work/shot.yaml" --var OUT="$work/loop" --frames "$f" --quiet; done
loop="$(awk -v a="$start" -v b="$(seconds)" 'BEGIN { print b - a }')"

for ((f = 1; f <= frames; ++f)); do
  name="$(printf 'comp.%04d.exr' "$f")"
  cmp -s "$work/shot/$name" "$work/loop/$name" || { echo "frame $f differs between the two ways" >&2; exit 1; }
done

printf 'frames: %d of 1280x720, %s cores, load average before: %s\n' "$frames" "$(nproc)" "$load"
printf '| way | wall | frames/s |\n| --- | --- | --- |\n'
printf '| one process (`render --frames 1-%d`) | %.1f s | %.2f |\n' "$frames" "$shot" "$(awk -v n="$frames" -v t="$shot" 'BEGIN { print n / t }')"
printf '| a process per frame (`render --frames F`, %d times) | %.1f s | %.2f |\n' "$frames" "$loop" "$(awk -v n="$frames" -v t="$loop" 'BEGIN { print n / t }')"
printf 'one process is %.2fx the speed of the loop; every frame is byte-identical both ways\n' "$(awk -v a="$loop" -v b="$shot" 'BEGIN { print a / b }')"
printf 'load average after: %s\n' "$(cut -d' ' -f1-3 /proc/loadavg)"
