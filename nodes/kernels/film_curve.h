#pragma once
// The user function F of the paper's film space ("a gamma, or a LUT drawn by a Bezier curve")
// and its inverse. F must be invertible on the whole real line so that FromFilmSpace can undo
// it after any amount of mixing, HDR values included.
#include <cstdint>
#include <cstring>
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
    // invert() of n values at once, into x (may be y). A gamma curve takes a vectorised path
    // (fastSignedPowers): within 1e-11 of pow like invert(), but its floats may differ from
    // invert()'s in the last bit for a few values in a million. A points curve: invert() each.
    void invertMany(const double* y, double* x, size_t n) const;
    // apply() of n values at once, into y (may be x): the same paths as invertMany().
    void applyMany(const double* x, double* y, size_t n) const;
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

// sign(x) |x|^g of n values (out may be x), the batch form of FilmCurve's gamma: log2 and exp2
// as polynomials, branch-free so the loop vectorises (AVX2 where the CPU has it, chosen at run
// time). Relative error under 1e-13 where |g log2 |x|| < 1000 and x is a normal double, the
// error of the formula itself (a rounding of g log2 |x| moves the result by that many ulps);
// every other x (0, subnormals, Inf, NaN, results beyond double) goes through libm, as the
// scalar path computes it.
void fastSignedPowers(const double* x, double* out, size_t n, double g);

// F of every value a half float holds, computed once (61441 values, ~1 ms): colours read from
// half files, the usual plate, then take F from the table instead of a log2 and an exp2 each,
// with the same bits (an entry is apply() of that very value). Any other value goes to apply().
class HalfCurveTable {
public:
    explicit HalfCurveTable(const FilmCurve& curve);
    double apply(float x) const {
        uint32_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        return isHalf(bits) ? table_[indexOf(bits)] : curve_.apply(x);
    }
    // apply() of n float values (held as doubles) at once, into y (may be x): halves from the
    // table, the others through FilmCurve::applyMany (a gamma's batch path).
    void applyMany(const double* x, double* y, size_t n) const;

private:
    // A normal half (float exponent 113..142, the 13 low mantissa bits 0) or a zero.
    static bool isHalf(uint32_t bits) {
        const uint32_t exponent = (bits >> 23) & 0xFF;
        return (exponent - 113u <= 142u - 113u && (bits & 0x1FFFu) == 0) || (bits & 0x7FFFFFFFu) == 0;
    }
    static size_t indexOf(uint32_t floatBits) {  // the half's own bit pattern
        const uint32_t sign = floatBits >> 31, magnitude = floatBits & 0x7FFFFFFFu;
        const uint32_t half = magnitude == 0 ? 0 : ((((magnitude >> 23) - 112u) << 10) | ((magnitude >> 13) & 0x3FFu));
        return size_t(sign << 15 | half);
    }
    FilmCurve curve_;
    std::vector<double> table_;  // by half bit pattern; only zeros and normals are filled
};

}  // namespace filmcomp::kernels
