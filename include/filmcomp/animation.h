#pragma once
// Keyframed parameters. Any number in a node's parameters (or in a list or map inside them) may be
// a curve, `{keys: [[frame, value], ...], interpolation: linear | smooth | step}`, or the plain
// word `frame` for the frame being rendered. A render at a frame sees plain numbers: the graph
// resolves curves before nodes read their parameters.
#include <filmcomp/api.h>
#include <filmcomp/value.h>

#include <optional>
#include <utility>
#include <vector>

namespace filmcomp {

class FILMCOMP_API Curve {
public:
    enum class Interpolation { Linear, Smooth, Step };

    // The curve `v` declares, or nullopt when `v` is not a curve (not a map with 'keys'). Throws
    // Error at the offending value when it is one but malformed: keys not [frame, value] pairs of
    // finite numbers, frames not strictly increasing, no keys, an unknown interpolation or key.
    static std::optional<Curve> parse(const Value& v);

    // The value at `frame`. Before the first key and after the last: the end key's value
    // (constant extrapolation, as Nuke's default). linear: straight lines; step: the value of the
    // last key at or before `frame`; smooth: a monotone cubic (Fritsch-Carlson / Steffen) through
    // the keys, which never overshoots them, so between two keys it stays between their values.
    double at(double frame) const;

    const std::vector<std::pair<double, double>>& keys() const { return keys_; }
    Interpolation interpolation() const { return interpolation_; }

private:
    std::vector<std::pair<double, double>> keys_;
    Interpolation interpolation_ = Interpolation::Linear;
};

// Whether `v`, or anything inside it, is a curve or the plain word `frame`.
FILMCOMP_API bool isAnimated(const Value& v);

// Throws, as Curve::parse does, for the first malformed curve inside `v`: scene loading calls it so
// that bad keys are reported before anything renders, whatever frame is rendered.
FILMCOMP_API void checkCurves(const Value& v);

// `v` with every curve inside it replaced by its number at `frame`, and every plain word `frame`
// by the frame, each keeping its location.
FILMCOMP_API Value atFrame(const Value& v, double frame);

}  // namespace filmcomp
