#include "nodes/kernels/film_curve.h"

#include <algorithm>
#include <cmath>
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

}  // namespace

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
