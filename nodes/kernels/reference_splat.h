#pragma once
// The brute-force scatter: the test oracle for ExactAccumulator and the speed baseline of its
// benchmark. Deliberately naive, one pixel at a time, so it is obviously right.
#include <filmcomp/box.h>

#include "nodes/kernels/stain.h"

namespace filmcomp::kernels {

// Adds double(values[c] * span.weight) (the product in float, as ExactAccumulator does) to
// every pixel of `box` that the stain around (cx, cy) covers. `acc` holds channels doubles per
// pixel, row-major over the box: pixel (x, y) at ((y - box.y0) * box.width() + x - box.x0) *
// channels.
void referenceSplat(double* acc, const Box2i& box, int channels, int cx, int cy,
                    const Stain& stain, const float* values);

}  // namespace filmcomp::kernels
