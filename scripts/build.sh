#!/usr/bin/env bash
# Configures and builds filmcomp into build/ (or build-<sanitizer>/ with --sanitize KIND).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
extra=()
if [[ "${1:-}" == "--sanitize" ]]; then
  kind="${2:?--sanitize needs address or thread}"
  [[ "$kind" == address || "$kind" == thread ]] || { echo "--sanitize takes address or thread" >&2; exit 2; }
  build="$root/build-$kind"
  # Sanitised builds are for the test suite; benchmarks would only be slow.
  extra=(-DFILMCOMP_SANITIZE="$kind" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFILMCOMP_BUILD_BENCHMARKS=OFF)
fi
cmake -S "$root" -B "$build" -G Ninja "${extra[@]}" >/dev/null
# Quiet on success; the whole compiler output on failure.
if ! ninja -C "$build" >"$build/build.log" 2>&1; then
  cat "$build/build.log" >&2
  exit 1
fi
echo "$build"
