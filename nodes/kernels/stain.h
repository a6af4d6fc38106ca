#pragma once
// Stains: an aperture rasterised at one blur diameter, as horizontal spans of pixel offsets.
// The paper's "mask matrices M_i" (§5), stored as spans so a scatter costs per row, not per
// pixel (see exact_accumulator.h).
#include "nodes/kernels/aperture.h"
#include "nodes/kernels/stain_profile.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace filmcomp::kernels {

// Offsets relative to the source pixel in IMAGE coordinates (y down): the stain covers pixels
// (cx + x, cy + dy) for x in [x0, x1). `weight` scales the source value on this span: 1 for
// Defocus's binary stains, the pixel's coverage and / or its brightness profile otherwise.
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
    double weightSum = 0;     // sum of weight over covered offsets (== pixelCount for binary, flat stains)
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
// With `weights` (a brightness profile, stain_profile.h) every selected pixel weighs the profile
// at its centre, a multiple of 1 / kProfileSteps; pixels weighing 0 are left out (and a stain
// left empty is the identity). Null or a flat profile: the stain above, bit for bit.
Stain rasterizeStain(const ApertureShape& shape, double diameter, const RadialWeights* weights = nullptr);

// Coverage weights are multiples of this quantum (2^-16): exact in float, so value * weight and
// the energy share 1 / weightSum are the same numbers on every machine, and weightSum, summed
// in double, is exact. A pixel covered by less than half a quantum is left out; weightSum counts
// only what is kept, so an energy stain still conserves the source's light exactly.
constexpr double kCoverageQuantum = 1.0 / 65536;

// Anti-aliased rule: offset (dx, dy) weighs the exact area of the aperture inside its pixel
// square [dx - 1/2, dx + 1/2] x [dy - 1/2, dy + 1/2] (mapped as above: u = x * s, v = -y * s),
// in pixels, rounded to the quantum. Exact for the straight edges the shape is made of (a Bezier
// is flattened to 1e-5, an image mask is its cells' edges: both analytic, no supersampling), up
// to double rounding. Interior pixels are weight-1 spans, partial ones their own spans (equal
// weights merged). A stain reaches |dx|, |dy| < diameter / 2 + 1/2.
// Small stains: while the aperture covers less than one pixel in all (diameter <= 1 always;
// a hexagon up to 1.24 px), the source pixel also keeps what it misses (its weight is raised so
// the weights sum to 1). So diameter <= 1 is exactly the identity, and from there the stain
// grows continuously: weightSum = max(1, aperture area in px^2), no jump at 1 px.
// With `weights`, each pixel's coverage (in quanta) is multiplied by the profile's steps at its
// centre / kProfileSteps and rounded to the quantum, before the small-stain rule (so a profiled
// stain too grows from the identity continuously). Throws std::invalid_argument as
// rasterizeStain does.
Stain coverageStain(const ApertureShape& shape, double diameter, const RadialWeights* weights = nullptr);

// How the stains of a bank are drawn: the paper's binary masks, or anti-aliased.
enum class StainEdge { Binary, Coverage };

// Which levels a diameter scatters through: a fraction `next` of its light through level + 1,
// the rest through `level`.
struct LevelBlend {
    int level = 0;
    float next = 0;  // in [0, 1); 0 = the level alone
};

// A stain per blur level, shared by every tile of a render (paper: 256 levels of one shape).
// Level i has diameter i * maxDiameter / (levels - 1), so level 0 is the identity.
// Immutable after construction: all methods are const and safe to call from many threads.
class StainBank {
public:
    // Throws std::invalid_argument for levels < 2 or maxDiameter outside [0, kMaxStainDiameter].
    // Every level is weighed by `profile` (flat: as without one, bit for bit).
    StainBank(const ApertureShape& shape, double maxDiameter, int levels, StainEdge edge = StainEdge::Binary,
              const StainProfile& profile = {});

    int levels() const { return int(stains_.size()); }
    // Throws std::out_of_range for a level outside [0, levels()).
    const Stain& stain(int level) const { return stains_.at(size_t(level)); }
    double diameter(int level) const;
    // The nearest level (ties upward), clamped to [0, levels() - 1]; NaN -> 0.
    int levelFor(double diameter) const;
    // Binary banks: levelFor() alone (the paper snaps to the nearest mask). Coverage banks
    // interpolate: a diameter between two levels blends them linearly, so a stain's edge moves
    // continuously with its diameter. Clamped like levelFor; NaN -> level 0.
    LevelBlend blendFor(double diameter) const;
    int maxReach() const { return maxReach_; }
    // Raises the level's reach to at least `reach` (and maxReach with it), for a scatter that
    // sends the level's sources through something a little wider than its spans (quality: fast's
    // outlines, stain_outline.h). Only while the bank is not yet shared between threads.
    void widenReach(int level, int reach);

private:
    std::vector<Stain> stains_;
    double maxDiameter_ = 0;
    int maxReach_ = 0;
    StainEdge edge_;
};

}  // namespace filmcomp::kernels
