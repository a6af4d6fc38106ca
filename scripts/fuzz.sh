#!/usr/bin/env bash
# Fuzzes with libFuzzer (ASan + UBSan), each target for SECONDS seconds (default 60):
#   scripts/fuzz.sh [SECONDS] [TARGET] [libFuzzer options...]
# TARGET is scene (the scene loader, tests/fuzz/fuzz_scene_loader.cpp), read (image files through
# Read and aperture images, tests/fuzz/fuzz_read_image.cpp) or all (the default: one after the
# other, so `scripts/fuzz.sh 60` takes two minutes of fuzzing).
# Builds build-fuzz/fuzz_<target> with clang++ straight from the sources (no CMake). The scene
# target is seeded with examples/*.yaml and tests/bad_scenes/*.yaml, the read target with tiny
# valid images made here with oiiotool (scanline, tiled, multi-part, MIP-mapped EXR; PNG, TIFF,
# JPEG...). What a target finds stays in build-fuzz/corpus/<target>/, crash reproducers in
# build-fuzz/artifacts/<target>/. Each target ends with one line:
#   fuzz <target>: N executions in S s, 0 crashes
# and the script exits non-zero when a fuzzer found a crash, a leak, a timeout or undefined
# behaviour. Reproduce one with: build-fuzz/fuzz_<target> build-fuzz/artifacts/<target>/crash-...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage="usage: scripts/fuzz.sh [SECONDS] [scene|read|all] [libFuzzer options...]"
seconds="${1:-60}"
shift || true
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "$usage" >&2; exit 2; }
which="all"
if [[ $# -gt 0 && "$1" != -* ]]; then
  which="$1"
  shift
fi
case "$which" in
  scene) targets=(scene_loader) ;;
  read) targets=(read_image) ;;
  all) targets=(scene_loader read_image) ;;
  *) echo "$usage" >&2; exit 2 ;;
esac

"$root/scripts/install_deps.sh" --fuzz
out="$root/build-fuzz"
mkdir -p "$out/obj"

# CMake's configure step alone makes the generated sources (version.h, the compiled-in OCIO config).
cmake -S "$root" -B "$out/cmake" -G Ninja -DFILMCOMP_BUILD_TESTS=OFF -DFILMCOMP_BUILD_BENCHMARKS=OFF \
  -DFILMCOMP_BUILD_PYTHON=OFF >/dev/null

# A generated Ninja file gives incremental rebuilds with header dependencies for free.
cxxflags="-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
cxxflags+=" -I$root/include -I$out/cmake/include -I$root"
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
  engine=()
  for src in "$root"/graph/*.cpp "$root"/engine/*.cpp "$root"/nodes/*.cpp "$root"/nodes/kernels/*.cpp \
             "$out"/cmake/generated/*.cpp "$root"/tests/fuzz/*.cpp; do
    obj="obj/$(realpath --relative-to="$root" "$src" | tr / _).o"
    echo "build $obj: cxx $src"
    # Only the targets themselves get the fuzzer's coverage hooks and entry point.
    if [[ "$src" == */tests/fuzz/* ]]; then
      echo "  extra = -fsanitize=fuzzer"
    else
      echo "  extra = -fsanitize=fuzzer-no-link"
      engine+=("$obj")
    fi
  done
  # Each target is its own program: every one defines LLVMFuzzerTestOneInput.
  for src in "$root"/tests/fuzz/fuzz_*.cpp; do
    name="$(basename "$src" .cpp)"
    echo "build $name: link obj/tests_fuzz_$name.cpp.o ${engine[*]}"
  done
} > "$out/build.ninja.new"
cmp -s "$out/build.ninja.new" "$out/build.ninja" 2>/dev/null || mv "$out/build.ninja.new" "$out/build.ninja"
rm -f "$out/build.ninja.new"
if ! ninja -C "$out" "${targets[@]/#/fuzz_}" >"$out/build.log" 2>&1; then
  cat "$out/build.log" >&2
  exit 1
fi

# The read target's seeds: byte 0 picks the extension, as kExtensions in fuzz_read_image.cpp
# lists them (+128: used as an aperture image), the rest is the file.
make_image_seeds() {
  local seeds="$1" tmp
  tmp="$(mktemp -d)"
  local extensions=(exr png tif jpg gif bmp tga hdr ppm dpx sgi webp)
  local i ext
  for i in "${!extensions[@]}"; do
    ext="${extensions[$i]}"
    oiiotool --pattern checker:width=2:height=2 6x5 4 -d uint8 -o "$tmp/rgba.$ext" >/dev/null 2>&1 \
      || oiiotool --pattern checker:width=2:height=2 6x5 3 -d uint8 -o "$tmp/rgba.$ext" >/dev/null 2>&1 || continue
    { printf "\\$(printf %03o "$i")"; cat "$tmp/rgba.$ext"; } > "$seeds/$ext"
  done
  # The EXR and TIFF variants Read treats on their own paths: tiled (tiles not dividing the
  # image), half/float, a data window off the origin, multi-part, MIP-mapped; 16-bit tiled TIFF.
  oiiotool --pattern fill:top=0:bottom=1 13x9 3 -d half --origin +2+3 -o "$tmp/scan.exr"
  oiiotool "$tmp/scan.exr" --tile 4 4 -d float -o "$tmp/tiled.exr"
  oiiotool "$tmp/scan.exr" "$tmp/tiled.exr" --siappend -o "$tmp/parts.exr"
  oiiotool --pattern checker 16x16 1 -d half -otex "$tmp/mip.exr" >/dev/null 2>&1
  oiiotool --pattern checker 13x9 3 -d uint16 --tile 16 16 -o "$tmp/tiled.tif"
  local f
  for f in scan.exr tiled.exr parts.exr mip.exr; do { printf '\000'; cat "$tmp/$f"; } > "$seeds/$f"; done
  { printf '\002'; cat "$tmp/tiled.tif"; } > "$seeds/tiled.tif"
  { printf '\201'; cat "$tmp/rgba.png"; } > "$seeds/aperture.png"
  { printf '\200'; cat "$tmp/tiled.exr"; } > "$seeds/aperture.exr"
  rm -rf "$tmp"
}

# The targets are not laid out beside a share/ folder: they use the shipped config by name.
export OCIO="$root/nodes/ocio/config.ocio"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=0
for target in "${targets[@]}"; do
  # Seeds are refreshed every run; what the fuzzer adds stays in corpus/<target>/.
  seeds="$out/seeds/$target" corpus="$out/corpus/$target" artifacts="$out/artifacts/$target"
  rm -rf "$seeds"
  mkdir -p "$seeds" "$corpus" "$artifacts"
  extra=()
  if [[ $target == scene_loader ]]; then
    cp "$root"/examples/*.yaml "$root"/tests/bad_scenes/*.yaml "$seeds/"
    extra=(-dict="$root/tests/fuzz/scene.dict" -max_len=4096)
  else
    make_image_seeds "$seeds"
    extra=(-max_len=65536)
  fi
  log="$out/fuzz_$target.log"
  status=0
  "$out/fuzz_$target" "$corpus" "$seeds" -max_total_time="$seconds" "${extra[@]}" -timeout=20 \
    -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$artifacts/" "$@" >"$log" 2>&1 || status=$?
  runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n 1 || true)"
  took="$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' | tail -n 1 || true)"
  crashes=0
  if [[ $status -ne 0 ]]; then
    crashes=1
    failed=1
    grep -E "ERROR|error|runtime error|SUMMARY|Test unit written|==[0-9]+==" "$log" | head -n 40 >&2 || true
  fi
  echo "fuzz $target: ${runs:-0} executions in ${took:-$seconds} s, $crashes crashes (log: ${log#$root/}, corpus: $(ls "$corpus" | wc -l) files)"
done
exit $failed
