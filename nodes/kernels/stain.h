#pragma once
// Stains: an aperture rasterised at one blur diameter, as horizontal spans of pixel offsets.
// The paper's "mask matrices M_i" (§5), stored as spans so a scatter costs per row, not per
// pixel (see exact_accumulator.h).
#include "nodes/kernels/aperture.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace filmcomp::kernels {

// Offsets relative to the source pixel in IMAGE coordinates (y down): the stain covers pixels
// (cx + x, cy + dy) for x in [x0, x1). `weight` scales the source value on this span; Defocus
// uses 1, later optical effects (flare rays with falloff) put their profile here.
struct Span {
    int dy = 0;
    int x0 = 0, x1 = 0;
    float weight = 1.0f;
};

// Build stains with rasterizeStain() or stainFromSpans(): the scatter trusts the derived fields
// (reach decides what it clips), so spans edited by hand must go through stainFromSpans again.
struct Stain {
    std::vector<Span> spans;  // sorted by dy then x0, none empty; rasterised ones are disjoint
    int reach = 0;            // max |dx| and |dy| of any covered offset
    int64_t pixelCount = 0;   // covered offsets (counted per span)
    double weightSum = 0;     // sum of weight over covered offsets (== pixelCount for Defocus)
};

// The largest stain diameter: it bounds how many contributions one pixel can receive, which the
// accumulator's fixed-point headroom needs (exact_accumulator.h).
constexpr double kMaxStainDiameter = 2048;

// Builds a stain from arbitrary spans (e.g. a flare ray with a weight profile): drops empty
// spans, sorts them by (dy, x0) and fills reach, pixelCount and weightSum. Overlapping spans are
// allowed; their pixels simply receive both contributions.
Stain stainFromSpans(std::vector<Span> spans);

// The source pixel alone with weight 1: a stain that changes nothing.
const Stain& identityStain();
bool isIdentity(const Stain& s);

// Sampling rule: with s = 2.0 / diameter, offset (dx, dy) is in the stain iff
// shape.inside(dx * s, -dy * s) (the pixel centre in screen units, y flipped). Consequences:
//  * the stain lies within |dx|, |dy| <= diameter / 2 (shapes are clipped to the unit square);
//  * diameter <= 1 gives exactly the source pixel {dy 0, [0, 1), weight 1}: the identity;
//  * should the rule select nothing (a shape that misses its centre, at a tiny diameter), the
//    stain is the identity as well, so no source ever loses its light.
// Spans touching on a row are merged. Throws std::invalid_argument for a negative, NaN or
// > kMaxStainDiameter diameter.
Stain rasterizeStain(const ApertureShape& shape, double diameter);

// A stain per blur level, shared by every tile of a render (paper: 256 levels of one shape).
// Level i has diameter i * maxDiameter / (levels - 1), so level 0 is the identity.
// Immutable after construction: all methods are const and safe to call from many threads.
class StainBank {
public:
    // Throws std::invalid_argument for levels < 2 or maxDiameter outside [0, kMaxStainDiameter].
    StainBank(const ApertureShape& shape, double maxDiameter, int levels);

    int levels() const { return int(stains_.size()); }
    // Throws std::out_of_range for a level outside [0, levels()).
    const Stain& stain(int level) const { return stains_.at(size_t(level)); }
    double diameter(int level) const;
    // The nearest level (ties upward), clamped to [0, levels() - 1]; NaN -> 0.
    int levelFor(double diameter) const;
    int maxReach() const { return maxReach_; }

private:
    std::vector<Stain> stains_;
    double maxDiameter_ = 0;
    int maxReach_ = 0;
};

}  // namespace filmcomp::kernels
