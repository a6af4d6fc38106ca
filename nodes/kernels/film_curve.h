#pragma once
// The user function F of the paper's film space ("a gamma, or a LUT drawn by a Bezier curve")
// and its inverse. F must be invertible on the whole real line so that FromFilmSpace can undo
// it after any amount of mixing, HDR values included.
#include <string>
#include <utility>
#include <vector>

namespace filmcomp::kernels {

class FilmCurve {
public:
    // F(x) = sign(x) |x|^gamma; gamma > 0 (as 2^(gamma log2 |x|): within 1e-11 of pow).
    static FilmCurve gamma(double g);
    // A monotone cubic Hermite curve (Fritsch-Carlson tangents: no overshoot, so it stays
    // invertible) through points with strictly increasing x and y, continued linearly with the
    // end tangents beyond the first and last points, so HDR values above the last point remain
    // invertible. Throws std::invalid_argument on fewer than 2 points or non-increasing values.
    static FilmCurve points(std::vector<std::pair<double, double>> pts);
    // Parses the text written by describe(), as carried in image metadata.
    static FilmCurve parse(const std::string& text);

    double apply(double x) const;
    // F^-1. On a points curve: Newton steps safeguarded by bisection inside the segment, to
    // relative 1e-12; nearly flat segments are ill-conditioned and lose accuracy accordingly.
    double invert(double y) const;
    std::string describe() const;  // "gamma 2.2" or "points x0 y0 x1 y1 ..."

private:
    struct Segment {
        double x0, x1, y0, y1, m0, m1;  // Hermite data: end points and end slopes
    };
    double hermite(const Segment& s, double x) const;
    double hermiteSlope(const Segment& s, double x) const;

    double gamma_ = 1.0;
    std::vector<Segment> segments_;  // empty = gamma curve
};

}  // namespace filmcomp::kernels
