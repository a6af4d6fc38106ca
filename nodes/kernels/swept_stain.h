#pragma once
// A stain swept along a motion path: what a source moving while the shutter is open lays on the
// film through its aperture (Defocus with vectors). Exposure is uniform over the shutter, so the
// source spends 1 / (path pixels) of it at each pixel of its path; its stain there is the
// aperture's. The sum is the Minkowski sum of stain and path, weighted.
#include "nodes/kernels/stain.h"

namespace filmcomp::kernels {

// `stain` placed at every pixel of `path` (a path of weight-1 pixels, e.g. segmentStain with
// weight 1), summed and divided by the path's pixel count, each weight rounded to the nearest
// multiple of kCoverageQuantum (pixels rounding to 0 are left out). `stain`'s weights must be
// multiples of the quantum (binary and coverage stains are), so the sum is exact in integers and
// the same on every machine. A one-pixel path gives `stain` itself; the identity stain gives the
// path. Throws std::invalid_argument for an empty path, path weights other than 1 or stain
// weights off the quantum.
Stain sweptStain(const Stain& stain, const Stain& path);

}  // namespace filmcomp::kernels
