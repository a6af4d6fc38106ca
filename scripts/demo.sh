#!/usr/bin/env bash
# Installs what is missing, builds, renders the example defocus scene and says where the image is.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh" >/dev/null
scene="${1:-$root/examples/defocus.yaml}"
"$root/build/bin/filmcomp" render "$scene" --stats "$root/build/demo_stats.json"
echo "statistics: $root/build/demo_stats.json"
