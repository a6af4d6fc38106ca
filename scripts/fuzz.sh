#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer (ASan + UBSan) for SECONDS seconds (default 60).
#   scripts/fuzz.sh [SECONDS] [libFuzzer options...]
# Builds build-fuzz/fuzz_scene_loader with clang++ straight from the sources (no CMake), seeds it
# with examples/*.yaml and tests/bad_scenes/*.yaml, keeps what it finds in build-fuzz/corpus/ and
# crash reproducers in build-fuzz/artifacts/. Ends with one line:
#   fuzz: N executions in S s, 0 crashes
# and exits non-zero when the fuzzer found a crash, a leak, a timeout or undefined behaviour.
# Reproduce one with: build-fuzz/fuzz_scene_loader build-fuzz/artifacts/crash-...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh [SECONDS] [libFuzzer options...]" >&2; exit 2; }

"$root/scripts/install_deps.sh" --fuzz
out="$root/build-fuzz"
mkdir -p "$out/obj" "$out/corpus" "$out/artifacts"

# A generated Ninja file gives incremental rebuilds with header dependencies for free.
cxxflags="-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
cxxflags+=" -I$root/include -I$root -DFILMCOMP_DEFAULT_OCIO_CONFIG=\\\"$root/nodes/ocio/config.ocio\\\""
cxxflags+=" $(pkg-config --cflags OpenImageIO OpenColorIO yaml-cpp tbb)"
libs="$(pkg-config --libs OpenImageIO OpenColorIO yaml-cpp tbb) -lpthread"
{
  echo "cxx = clang++"
  echo "cxxflags = $cxxflags"
  echo "rule cxx"
  echo "  command = \$cxx \$cxxflags \$extra -MMD -MF \$out.d -c \$in -o \$out"
  echo "  depfile = \$out.d"
  echo "  deps = gcc"
  echo "rule link"
  echo "  command = \$cxx -fsanitize=fuzzer,address,undefined \$in -o \$out $libs"
  objects=()
  for src in "$root"/graph/*.cpp "$root"/engine/*.cpp "$root"/nodes/*.cpp "$root"/nodes/kernels/*.cpp \
             "$root"/tests/fuzz/*.cpp; do
    obj="obj/$(realpath --relative-to="$root" "$src" | tr / _).o"
    objects+=("$obj")
    echo "build $obj: cxx $src"
    # Only the target itself gets the fuzzer's coverage hooks and entry point.
    [[ "$src" == */tests/fuzz/* ]] && echo "  extra = -fsanitize=fuzzer" || echo "  extra = -fsanitize=fuzzer-no-link"
  done
  echo "build fuzz_scene_loader: link ${objects[*]}"
} > "$out/build.ninja.new"
cmp -s "$out/build.ninja.new" "$out/build.ninja" 2>/dev/null || mv "$out/build.ninja.new" "$out/build.ninja"
rm -f "$out/build.ninja.new"
if ! ninja -C "$out" >"$out/build.log" 2>&1; then
  cat "$out/build.log" >&2
  exit 1
fi

# Seeds are refreshed every run; what the fuzzer adds stays in corpus/.
rm -rf "$out/seeds"
mkdir -p "$out/seeds"
cp "$root"/examples/*.yaml "$root"/tests/bad_scenes/*.yaml "$out/seeds/"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
log="$out/fuzz.log"
status=0
"$out/fuzz_scene_loader" "$out/corpus" "$out/seeds" \
  -max_total_time="$seconds" -dict="$root/tests/fuzz/scene.dict" -max_len=4096 -timeout=20 \
  -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$out/artifacts/" "$@" >"$log" 2>&1 || status=$?
runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n 1 || true)"
took="$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' | tail -n 1 || true)"
crashes=0
if [[ $status -ne 0 ]]; then
  crashes=1
  grep -E "ERROR|error|runtime error|SUMMARY|Test unit written|==[0-9]+==" "$log" | head -n 40 >&2 || true
fi
echo "fuzz: ${runs:-0} executions in ${took:-$seconds} s, $crashes crashes (log: ${log#$root/}, corpus: $(ls "$out/corpus" | wc -l) files)"
exit $status
