#!/usr/bin/env bash
# Installs what is missing, builds, renders the example defocus scene and says where the image is.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh" >/dev/null
scene="${1:-$root/examples/defocus.yaml}"
# The example scenes read examples/plate.exr, made by a script (deterministic, a few seconds).
plate="$root/examples/plate.exr"
if [[ ! -f "$plate" || "$root/scripts/make_example_plate.py" -nt "$plate" ]]; then
  /usr/bin/python3 "$root/scripts/make_example_plate.py" --out "$plate"
fi
log="$root/build/demo_render.log"
"$root/build/bin/filmcomp" render "$scene" --stats "$root/build/demo_stats.json" | tee "$log"
echo "statistics: $root/build/demo_stats.json"
# Where the viewable picture went: every PNG the scene wrote.
png="$(sed -n 's/^wrote \(.*\.png\)$/\1/p' "$log")"
if [[ -n "$png" ]]; then
  while IFS= read -r f; do echo "image: $(realpath "$f")"; done <<<"$png"
else
  echo "image: (the scene wrote no PNG)"
fi
