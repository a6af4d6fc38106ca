#pragma once
// Straight paths as stains: a motion-blur streak, a flare ray. Exact rasterisation (no sampling
// in time), so a streak is the same set of pixels whichever tile asks for it.
#include "nodes/kernels/stain.h"

#include <functional>

namespace filmcomp::kernels {

// Pixels of the segment from a to b (offsets from the source pixel, image coordinates, y down).
// Rule: step along the major axis over the integer positions m with a_major <= m < b_major
// (ordered from a to b, half-open like every span here), taking the minor coordinate rounded to
// the nearest pixel (halves away from zero). So a horizontal segment from -20 to +20 covers 40
// pixels, -20 ... 19, and a path shorter than one pixel along its major axis may cover none.
// `weight(t)` gives each pixel's weight from its position t in [0, 1) along the segment.
// The unit pixel-space direction (y down) of a screen angle in degrees, counter-clockwise from +x
// with y up, as artists give angles.
struct Direction {
    double dx, dy;
};
Direction screenDirection(double degrees);

Stain segmentStain(double ax, double ay, double bx, double by, const std::function<float(double t)>& weight);

}  // namespace filmcomp::kernels
