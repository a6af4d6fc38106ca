#include "nodes/kernels/film_curve.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace filmcomp::kernels {

FilmCurve FilmCurve::gamma(double g) {
    if (!(g > 0) || !std::isfinite(g)) throw std::invalid_argument("gamma must be a positive number");
    FilmCurve c;
    c.gamma_ = g;
    return c;
}

FilmCurve FilmCurve::points(std::vector<std::pair<double, double>> pts) {
    if (pts.size() < 2) throw std::invalid_argument("a curve needs at least 2 points");
    for (size_t i = 0; i < pts.size(); ++i) {
        if (!std::isfinite(pts[i].first) || !std::isfinite(pts[i].second))
            throw std::invalid_argument("curve points must be finite");
        if (i > 0 && !(pts[i].first > pts[i - 1].first && pts[i].second > pts[i - 1].second))
            throw std::invalid_argument("curve points must increase strictly in x and y (F must be invertible)");
    }
    // Fritsch-Carlson: secant slopes, tangents averaged then limited so each segment is monotone.
    const size_t n = pts.size();
    std::vector<double> secant(n - 1), tangent(n);
    for (size_t i = 0; i + 1 < n; ++i)
        secant[i] = (pts[i + 1].second - pts[i].second) / (pts[i + 1].first - pts[i].first);
    tangent[0] = secant[0];
    tangent[n - 1] = secant[n - 2];
    for (size_t i = 1; i + 1 < n; ++i) tangent[i] = 0.5 * (secant[i - 1] + secant[i]);
    for (size_t i = 0; i + 1 < n; ++i) {
        const double a = tangent[i] / secant[i], b = tangent[i + 1] / secant[i];
        const double r = a * a + b * b;
        if (r > 9) {
            const double t = 3 / std::sqrt(r);
            tangent[i] = t * a * secant[i];
            tangent[i + 1] = t * b * secant[i];
        }
    }
    FilmCurve c;
    for (size_t i = 0; i + 1 < n; ++i)
        c.segments_.push_back({pts[i].first, pts[i + 1].first, pts[i].second, pts[i + 1].second, tangent[i],
                               tangent[i + 1]});
    return c;
}

FilmCurve FilmCurve::parse(const std::string& text) {
    std::istringstream in(text);
    std::string kind;
    in >> kind;
    if (kind == "gamma") {
        double g = 0;
        in >> g;
        return gamma(g);
    }
    if (kind == "points") {
        std::vector<std::pair<double, double>> pts;
        double x, y;
        while (in >> x >> y) pts.emplace_back(x, y);
        return points(pts);
    }
    throw std::invalid_argument("not a film curve: '" + text + "'");
}

std::string FilmCurve::describe() const {
    std::ostringstream os;
    os << std::setprecision(17);
    if (segments_.empty()) {
        os << "gamma " << gamma_;
    } else {
        os << "points";
        for (const Segment& s : segments_) os << " " << s.x0 << " " << s.y0;
        os << " " << segments_.back().x1 << " " << segments_.back().y1;
    }
    return os.str();
}

namespace {

// sign(x) |x|^g as 2^(g log2 |x|): libm's pow was a third of a film-space round trip's CPU (9
// calls a pixel); exp2 and log2 take 0.6 of its time. Their error grows with |g log2 x| (an ulp
// of it, relative): below 1e-11 over every float magnitude at gammas 0.1 to 7
// (tests/kernels/test_film_curve.cpp), far below the float the value is stored as. 0, +-1, Inf
// and NaN come out as pow's.
double signedPower(double x, double g) { return std::copysign(std::exp2(g * std::log2(std::fabs(x))), x); }

// c[0] x^(N-1) + ... + c[N-1], by Horner's rule (a loop of fixed length: unrolled, so the caller
// still vectorises).
template <size_t N>
inline double horner(const double (&c)[N], double x) {
    double p = c[0];
    for (size_t i = 1; i < N; ++i) p = p * x + c[i];
    return p;
}

// atanh(s) / s = sum of z^k / (2k + 1), z = s^2, to z^10; e^r = sum of r^k / k!, to r^14.
constexpr double kAtanhSeries[] = {1.0 / 21, 1.0 / 19, 1.0 / 17, 1.0 / 15, 1.0 / 13, 1.0 / 11,
                                   1.0 / 9,  1.0 / 7,  1.0 / 5,  1.0 / 3,  1.0};
constexpr double kExpSeries[] = {1.0 / 87178291200.0, 1.0 / 6227020800.0, 1.0 / 479001600.0, 1.0 / 39916800.0,
                                 1.0 / 3628800.0,     1.0 / 362880.0,     1.0 / 40320.0,     1.0 / 5040.0,
                                 1.0 / 720.0,         1.0 / 120.0,        1.0 / 24.0,        1.0 / 6.0,
                                 0.5,                 1.0,                1.0};

// The vectorised body: no branch, no call. Flags (in `special`) the values it cannot take.
// Not cloned under ThreadSanitizer: it instruments the resolver that picks a clone, and the
// loader runs that before TSan's runtime is up, so every TSan binary crashed at start-up. A TSan
// build checks threads, not the AVX2 path.
#if !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("avx2", "default")))
#endif
void signedPowersBody(const double* x, double* out, uint8_t* special, size_t n, double g) {
    constexpr double kLog2e = 1.4426950408889634074;  // 1 / ln 2
    constexpr double kLn2 = 0.69314718055994530942;
    constexpr uint64_t kSqrt2Bits = 0x3FF6A09E667F3BCDull;  // sqrt 2
    constexpr uint64_t k1000Bits = 0x408F400000000000ull;   // 1000.0
    constexpr double kTwo52 = 4503599627370496.0;      // 2^52
    constexpr double kRound = 6755399441055744.0;      // 2^52 + 2^51: adding it rounds to an integer
    for (size_t i = 0; i < n; ++i) {
        uint64_t bits;
        std::memcpy(&bits, &x[i], sizeof bits);
        const uint64_t magnitude = bits & 0x7FFFFFFFFFFFFFFFull;
        const uint64_t biased = magnitude >> 52;
        // |x| = m 2^e, m in [1, 2), then halved above sqrt 2 so that log(m) is small either way.
        uint64_t mantissaBits = (magnitude & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull;
        // Above sqrt 2 (compared as integers: positive doubles order as their bits), m is halved
        // by taking 1 from its exponent field and e grows by 1: no branch, no int64 to double
        // conversion (AVX2 has none), so the loop vectorises.
        const uint64_t high = uint64_t(mantissaBits > kSqrt2Bits);
        mantissaBits -= high << 52;
        double m;
        std::memcpy(&m, &mantissaBits, sizeof m);
        // e as a double: 2^52 + (biased + high), minus 2^52 + 1023.
        uint64_t exponentBits = (biased + high) | 0x4330000000000000ull;
        double e;
        std::memcpy(&e, &exponentBits, sizeof e);
        e = e - (kTwo52 + 1023);
        // ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.1716: the series to s^21 (< 1e-17).
        const double s = (m - 1) / (m + 1), z = s * s;
        const double p = horner(kAtanhSeries, z);
        const double log2x = e + 2 * s * p * kLog2e;
        const double t = g * log2x;
        // 2^t = 2^k e^(f ln 2), k the integer nearest t, |f ln 2| <= 0.347: Taylor to degree 14.
        const double shifted = t + kRound;
        const double k = shifted - kRound;
        const double r = (t - k) * kLn2;
        const double q = horner(kExpSeries, r);
        uint64_t kBits;
        std::memcpy(&kBits, &shifted, sizeof kBits);
        // k's two's complement is in the low bits of `shifted`; 2^k by its exponent field.
        const uint64_t scaleBits = ((kBits + 1023) & 0x7FF) << 52;
        double scale;
        std::memcpy(&scale, &scaleBits, sizeof scale);
        const double result = q * scale;
        uint64_t resultBits;
        std::memcpy(&resultBits, &result, sizeof resultBits);
        resultBits |= bits & 0x8000000000000000ull;  // the sign of x
        std::memcpy(&out[i], &resultBits, sizeof resultBits);
        // Zero, subnormal, Inf, NaN (biased 0 or 0x7FF), or 2^k beyond the normal exponents.
        uint64_t tBits;
        std::memcpy(&tBits, &t, sizeof tBits);
        const uint64_t outside = uint64_t(biased - 1 > 0x7FD) | uint64_t((tBits & 0x7FFFFFFFFFFFFFFFull) >= k1000Bits);
        special[i] = uint8_t(outside);
    }
}

}  // namespace

void fastSignedPowers(const double* x, double* out, size_t n, double g) {
    constexpr size_t kBlock = 256;
    double in[kBlock];
    uint8_t special[kBlock];
    for (size_t at = 0; at < n; at += kBlock) {
        const size_t count = std::min(kBlock, n - at);
        std::copy_n(x + at, count, in);  // out may be x: the fix-ups below need the inputs
        signedPowersBody(in, out + at, special, count, g);
        for (size_t i = 0; i < count; ++i)
            if (special[i]) out[at + i] = signedPower(in[i], g);
    }
}

void FilmCurve::invertMany(const double* y, double* x, size_t n) const {
    if (segments_.empty()) return fastSignedPowers(y, x, n, 1.0 / gamma_);
    for (size_t i = 0; i < n; ++i) x[i] = invert(y[i]);
}

void FilmCurve::applyMany(const double* x, double* y, size_t n) const {
    if (segments_.empty()) return fastSignedPowers(x, y, n, gamma_);
    for (size_t i = 0; i < n; ++i) y[i] = apply(x[i]);
}

double FilmCurve::hermite(const Segment& s, double x) const {
    const double h = s.x1 - s.x0, t = (x - s.x0) / h;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * s.y0 + (t3 - 2 * t2 + t) * h * s.m0 + (-2 * t3 + 3 * t2) * s.y1 +
           (t3 - t2) * h * s.m1;
}

double FilmCurve::hermiteSlope(const Segment& s, double x) const {
    const double h = s.x1 - s.x0, t = (x - s.x0) / h;
    const double t2 = t * t;
    return ((6 * t2 - 6 * t) * s.y0 + (3 * t2 - 4 * t + 1) * h * s.m0 + (-6 * t2 + 6 * t) * s.y1 +
            (3 * t2 - 2 * t) * h * s.m1) / h;
}

double FilmCurve::apply(double x) const {
    if (segments_.empty()) return signedPower(x, gamma_);
    if (std::isnan(x)) return x;  // no segment holds it (upper_bound would give the end)
    const Segment& first = segments_.front();
    const Segment& last = segments_.back();
    if (x <= first.x0) return first.y0 + (x - first.x0) * first.m0;
    if (x >= last.x1) return last.y1 + (x - last.x1) * last.m1;
    auto it = std::upper_bound(segments_.begin(), segments_.end(), x,
                               [](double v, const Segment& s) { return v < s.x1; });
    return hermite(*it, x);
}

double FilmCurve::invert(double y) const {
    if (segments_.empty()) return signedPower(y, 1.0 / gamma_);
    if (std::isnan(y)) return y;
    const Segment& first = segments_.front();
    const Segment& last = segments_.back();
    // End slopes are positive by construction except a degenerate flat end, which has no inverse
    // beyond it: clamp to the end point there.
    if (y <= first.y0) return first.m0 > 0 ? first.x0 + (y - first.y0) / first.m0 : first.x0;
    if (y >= last.y1) return last.m1 > 0 ? last.x1 + (y - last.y1) / last.m1 : last.x1;
    auto it = std::upper_bound(segments_.begin(), segments_.end(), y,
                               [](double v, const Segment& s) { return v < s.y1; });
    const Segment& s = *it;
    double lo = s.x0, hi = s.x1;
    double x = s.x0 + (y - s.y0) / (s.y1 - s.y0) * (s.x1 - s.x0);
    for (int i = 0; i < 60; ++i) {
        const double f = hermite(s, x) - y;
        if (f > 0) hi = x; else lo = x;
        if (std::fabs(f) <= 1e-12 * std::max(1.0, std::fabs(y))) break;
        const double d = hermiteSlope(s, x);
        double next = d > 0 ? x - f / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket
        x = next;
    }
    return x;
}

void HalfCurveTable::applyMany(const double* x, double* y, size_t n) const {
    constexpr size_t kBlock = 256;
    double others[kBlock];
    size_t at[kBlock];
    size_t count = 0;
    auto flush = [&] {
        curve_.applyMany(others, others, count);
        for (size_t k = 0; k < count; ++k) y[at[k]] = others[k];
        count = 0;
    };
    for (size_t i = 0; i < n; ++i) {
        const float v = float(x[i]);
        uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        if (isHalf(bits)) {
            y[i] = table_[indexOf(bits)];
            continue;
        }
        others[count] = x[i];
        at[count++] = i;
        if (count == kBlock) flush();
    }
    flush();
}

HalfCurveTable::HalfCurveTable(const FilmCurve& curve) : curve_(curve), table_(size_t(1) << 16, 0.0) {
    for (uint32_t sign = 0; sign < 2; ++sign) {
        table_[indexOf(sign << 31)] = curve.apply(sign ? -0.0 : 0.0);
        for (uint32_t exponent = 113; exponent <= 142; ++exponent)
            for (uint32_t mantissa = 0; mantissa < 1024; ++mantissa) {
                const uint32_t bits = sign << 31 | exponent << 23 | mantissa << 13;
                float x;
                std::memcpy(&x, &bits, sizeof x);
                table_[indexOf(bits)] = curve.apply(x);
            }
    }
}

}  // namespace filmcomp::kernels
