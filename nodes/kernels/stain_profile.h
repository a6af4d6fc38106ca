#pragma once
// The radial brightness profile of a stain (issue 15, lens character): a lens with spherical
// aberration concentrates a defocused point's light towards the rim of its bokeh ("soap bubble")
// on one side of the focus and towards the centre on the other; a soft (apodised) lens dims the
// edge. The profile weighs every stain pixel by where its centre lies between the aperture's
// centre (r = 0) and its outline (r = 1) along the ray through it, so a hexagon's flats are
// r = 1 as much as its corners.
#include "nodes/kernels/aperture.h"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace filmcomp::kernels {

// Profile weights are multiples of 1 / kProfileSteps: a row of a convex stain with a monotone
// profile then holds at most 2 * kProfileSteps + 1 runs of distinct weight whatever its width,
// so scattering it stays O(rows x runs) (a zig-zag profile or a ring shape has more: up to a run
// per pixel). The cost of a profiled stain grows with this number (docs/lens_character.md).
// The rounding moves a weight by at most 1 / 32 of the brightest.
constexpr int kProfileSteps = 16;

struct ProfilePoint {
    double r = 0, w = 0;
};

// A malformed profile; `point` is the index of the point at fault, or npos for the whole list.
class BadProfile : public std::invalid_argument {
public:
    static constexpr size_t npos = size_t(-1);
    BadProfile(const std::string& message, size_t point) : std::invalid_argument(message), point(point) {}
    size_t point;
};

// Brightness against r, linear between points. Default-constructed: flat (every weight 1), which
// leaves stains exactly as they are without a profile.
class StainProfile {
public:
    StainProfile() = default;
    // Throws BadProfile (the message says which rule) unless: at least 2 points, the
    // first r = 0, the last r = 1, r strictly increasing, every w finite and >= 0, not all 0.
    // The weights are scaled so the largest is 1.
    static StainProfile fromPoints(std::vector<ProfilePoint> points);
    // "flat", "rim" or "soft" (see presetNames()); throws BadProfile for another name.
    static StainProfile preset(const std::string& name);
    static const std::vector<std::string>& presetNames();

    bool isFlat() const { return points_.empty(); }
    // The weight at r (clamped to [0, 1]) in steps of 1 / kProfileSteps: 0 .. kProfileSteps.
    int steps(double r) const;
    const std::vector<ProfilePoint>& points() const { return points_; }  // empty when flat

private:
    std::vector<ProfilePoint> points_;
};

// The distance from the aperture's centre (the optical axis, u = v = 0) to its outline, per
// direction: the farthest point of the shape on each of kDirections rays, interpolated linearly
// in angle between them. The farthest, so an inner_radius hole or a concave notch does not move
// the rim. Built once per shape (a pass over its trapezoids), then read-only.
class ApertureRadii {
public:
    static constexpr int kDirections = 4096;
    explicit ApertureRadii(const ApertureShape& shape);
    // |(u, v)| over the outline's distance in that direction, clamped to [0, 1]; 1 where the
    // shape has nothing in that direction.
    double fraction(double u, double v) const;

private:
    std::vector<double> outline_;  // kDirections distances, direction k at angle -pi + k * 2 pi / kDirections
};

// What a stain rasteriser needs to weigh its pixels: the profile and the outline it is relative to.
struct RadialWeights {
    RadialWeights(const ApertureShape& shape, StainProfile profile) : profile(std::move(profile)), radii(shape) {}
    StainProfile profile;
    ApertureRadii radii;
};

}  // namespace filmcomp::kernels
