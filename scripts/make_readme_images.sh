#!/usr/bin/env bash
# Renders the example scenes and makes the README's before/after pictures in docs/images/:
#   plate_before.png    the synthetic night-city plate, sharp (examples/plate.exr)
#   defocus_after.png   examples/defocus.yaml: depth-driven defocus, artist curve, binary stains
#   defocus_camera.png  examples/defocus_camera.yaml: thin-lens camera, energy stains
#   constant.png        examples/constant.yaml: one stain size everywhere (the paper's Figure 8)
#   bokeh_zoom.png      a 3x close-up of the skyline bokeh in defocus_after (hexagonal stains)
#   motion_blur.png     examples/motion_blur.yaml: a camera pan in film space
#   flare.png           examples/flare.yaml: six-ray star filter on the bright lights
#   chain.png           examples/chain.yaml: a CG element merged over the plate, then Flare,
#                       Defocus and MotionBlur in one film space
#   focus_pull.png      examples/focus_pull.yaml: frames 1-4 of a keyframed focus pull, 2 x 2
#   lens_character.png  examples/lens_character.yaml: iris, anamorphic, mirror, anamorphic mirror
#                       bokeh (the same 320x180 of skyline from each), 2 x 2
#   cats_eye.png        examples/lens_character.yaml: optical vignetting over the whole frame
#   chromatic.png       examples/chromatic.yaml: circle, chromatic aberration, tricolour aperture
#                       image, both (the same 320x180 of skyline from each), 2 x 2
#   defocus_motion.png  examples/defocus_motion.yaml: near lamps passing a still wall, Defocus
#                       with vectors (left) | Defocus then MotionBlur (right)
#   profile.png         examples/profile.yaml: flat | rim | soft brightness profiles (the same
#                       320x300 of skyline from each, scaled to 640 wide), 3 x 1
# 640 px wide sRGB PNGs; needs a built filmcomp (scripts/build.sh) and oiiotool.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${FILMCOMP:-$root/build/bin/filmcomp}"  # FILMCOMP=path picks another build
out="$root/docs/images"
[[ -x "$bin" ]] || "$root/scripts/build.sh" >/dev/null
/usr/bin/python3 "$root/scripts/make_example_plate.py" >/dev/null
/usr/bin/python3 "$root/scripts/make_colour_aperture.py"
/usr/bin/python3 "$root/scripts/make_defocus_motion_plate.py"
mkdir -p "$out"
# oiiotool converts with filmcomp's own colour config, so both agree on "linear" and "sRGB".
export OCIO="$root/nodes/ocio/config.ocio"

for scene in defocus defocus_camera constant motion_blur flare chain focus_pull lens_character chromatic defocus_motion profile; do
  "$bin" render "$root/examples/$scene.yaml" --quiet
done

# A linear EXR -> a 640x360 sRGB PNG (filtered down in linear light, then encoded).
to_png() {
  oiiotool "$1" --ch R,G,B --resize 640x360 --colorconvert linear sRGB -d uint8 -o "$2"
}
to_png "$root/examples/plate.exr" "$out/plate_before.png"
to_png "$root/examples/out/defocus.exr" "$out/defocus_after.png"
to_png "$root/examples/out/defocus_camera.exr" "$out/defocus_camera.png"
to_png "$root/examples/out/constant.exr" "$out/constant.png"
for scene in motion_blur flare chain; do
  to_png "$root/examples/out/$scene.exr" "$out/$scene.png"
done
to_png "$root/examples/out/lens_cats_eye.exr" "$out/cats_eye.png"
# 213x120 px of the skyline, blown up 3x without smoothing so the stain edges stay visible.
oiiotool "$root/examples/out/defocus.exr" --ch R,G,B --cut 213x120+590+85 \
  --resize:filter=box 639x360 --colorconvert linear sRGB -d uint8 -o "$out/bokeh_zoom.png"

# The four frames of the focus pull, 320x180 each, left to right and top to bottom.
oiiotool $(for f in 1 2 3 4; do printf ' %s --ch R,G,B --resize 320x180' "$root/examples/out/focus_pull.000$f.exr"; done) \
  --mosaic 2x2 --colorconvert linear sRGB -d uint8 -o "$out/focus_pull.png"

# The same 320x180 px of skyline through the four irises of lens_character.yaml, 2 x 2.
oiiotool $(for f in iris anamorphic mirror anamorphic_mirror; do printf ' %s --ch R,G,B --cut 320x180+590+85' "$root/examples/out/lens_$f.exr"; done) \
  --mosaic 2x2 --colorconvert linear sRGB -d uint8 -o "$out/lens_character.png"

# The same skyline through chromatic.yaml's four per-colour stains, 2 x 2.
oiiotool $(for f in circle chromatic tricolour tricolour_chromatic; do printf ' %s --ch R,G,B --cut 320x180+590+85' "$root/examples/out/chromatic_$f.exr"; done) \
  --mosaic 2x2 --colorconvert linear sRGB -d uint8 -o "$out/chromatic.png"

# Joint | chained, each 640x360 halved to 320x180 side by side.
oiiotool "$root/examples/out/defocus_motion_joint.exr" --ch R,G,B --resize 320x180 \
  "$root/examples/out/defocus_motion_chained.exr" --ch R,G,B --resize 320x180 \
  --mosaic 2x1 --colorconvert linear sRGB -d uint8 -o "$out/defocus_motion.png"

# The same 320x300 px of skyline through the three profiles of profile.yaml, side by side, 4 stops
# darker: at the plate's exposure the lights clip to white discs that hide the profile.
oiiotool $(for f in flat rim soft; do printf ' %s --ch R,G,B --cut 320x300+590+60' "$root/examples/out/profile_$f.exr"; done) \
  --mosaic 3x1 --resize 640x200 --mulc 0.06 --colorconvert linear sRGB -d uint8 -o "$out/profile.png"

for f in plate_before defocus_after defocus_camera constant bokeh_zoom motion_blur flare chain focus_pull lens_character cats_eye chromatic defocus_motion profile; do
  printf '%s  %s bytes\n' "$out/$f.png" "$(stat -c %s "$out/$f.png")"
done
