#include "nodes/kernels/stain_profile.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace filmcomp::kernels {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double x) {
    std::ostringstream os;
    os << x;
    return os.str();
}

}  // namespace

StainProfile StainProfile::fromPoints(std::vector<ProfilePoint> points) {
    if (points.size() < 2)
        throw BadProfile("a profile needs at least 2 points [r, w], from r = 0 to r = 1", BadProfile::npos);
    if (points.front().r != 0)
        throw BadProfile("a profile's first point is at r = 0 (the centre), got " + number(points.front().r), 0);
    double largest = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        if (i > 0 && !(points[i].r > points[i - 1].r))
            throw BadProfile("a profile's r must increase from point to point, got " + number(points[i].r) + " after " +
                                 number(points[i - 1].r),
                             i);
        if (!(std::isfinite(points[i].w) && points[i].w >= 0))
            throw BadProfile("a profile's weights w must be finite and >= 0, got " + number(points[i].w), i);
        largest = std::max(largest, points[i].w);
    }
    if (points.back().r != 1)
        throw BadProfile("a profile's last point is at r = 1 (the outline), got " + number(points.back().r),
                         points.size() - 1);
    if (!(largest > 0)) throw BadProfile("a profile's weights cannot all be 0", BadProfile::npos);
    for (ProfilePoint& p : points) p.w /= largest;
    StainProfile profile;
    profile.points_ = std::move(points);
    return profile;
}

const std::vector<std::string>& StainProfile::presetNames() {
    static const std::vector<std::string> names{"flat", "rim", "soft"};
    return names;
}

StainProfile StainProfile::preset(const std::string& name) {
    if (name == "flat") return {};
    // Soap bubble (under-corrected spherical aberration, behind the focus): the light piles up
    // in the outer fifth, the centre keeps about a third.
    if (name == "rim") return fromPoints({{0, 0.3}, {0.6, 0.4}, {0.85, 0.65}, {1, 1}});
    // The other side of the focus, or an apodised lens: bright centre, dim edge.
    if (name == "soft") return fromPoints({{0, 1}, {0.5, 0.8}, {1, 0.15}});
    throw BadProfile("unknown profile '" + name + "' (flat, rim, soft or [[r, w], ...])", BadProfile::npos);
}

int StainProfile::steps(double r) const {
    if (points_.empty()) return kProfileSteps;
    r = std::clamp(r, 0.0, 1.0);
    // The segment [a, b] with a.r <= r <= b.r (points are few: a linear search).
    size_t k = 1;
    while (k + 1 < points_.size() && points_[k].r < r) ++k;
    const ProfilePoint &a = points_[k - 1], &b = points_[k];
    const double w = a.w + (r - a.r) / (b.r - a.r) * (b.w - a.w);
    return int(std::lround(w * kProfileSteps));
}

ApertureRadii::ApertureRadii(const ApertureShape& shape) : outline_(size_t(kDirections), 0.0) {
    const double step = 2 * kPi / kDirections;
    // The ray t * (cos, sin), t >= 0, meets a trapezoid (convex: horizontal bottom and top, a
    // left and a right side) on an interval of t; its upper end, if any, is a boundary point.
    auto farthest = [](const ApertureShape::Trapezoid& z, double cx, double sy) {
        double lo = 0, hi = INFINITY;
        // a * t <= b
        auto bound = [&](double a, double b) {
            if (a > 0) hi = std::min(hi, b / a);
            else if (a < 0) lo = std::max(lo, b / a);
            else if (b < 0) hi = -INFINITY;
        };
        bound(sy, z.vTop);
        bound(-sy, -z.vBottom);
        const double h = z.vTop - z.vBottom;
        // Inside is right of the upward left side and left of the upward right side.
        const double el = z.leftTop - z.leftBottom, er = z.rightTop - z.rightBottom;
        bound(el * sy - h * cx, el * z.vBottom - h * z.leftBottom);
        bound(h * cx - er * sy, h * z.rightBottom - er * z.vBottom);
        return lo <= hi ? hi : -INFINITY;
    };
    for (const ApertureShape::Trapezoid& z : shape.trapezoids()) {
        const double us[4] = {z.leftBottom, z.rightBottom, z.rightTop, z.leftTop};
        const double vs[4] = {z.vBottom, z.vBottom, z.vTop, z.vTop};
        // The directions the trapezoid spans: all of them when it holds (or nearly touches) the
        // centre, else less than half a turn around its first corner's direction.
        int first = 0, count = kDirections;
        const double minU = std::min({us[0], us[1], us[2], us[3]}), maxU = std::max({us[0], us[1], us[2], us[3]});
        if (!(minU <= 1e-9 && maxU >= -1e-9 && z.vBottom <= 1e-9 && z.vTop >= -1e-9)) {
            const double a0 = std::atan2(vs[0], us[0]);
            double dMin = 0, dMax = 0;
            for (int c = 1; c < 4; ++c) {
                const double d = std::remainder(std::atan2(vs[c], us[c]) - a0, 2 * kPi);
                dMin = std::min(dMin, d);
                dMax = std::max(dMax, d);
            }
            // One direction more on each side: the test below is exact, the angles need not be.
            first = int(std::floor((a0 + dMin + kPi) / step)) - 1;
            count = int(std::ceil((a0 + dMax + kPi) / step)) + 1 - first + 1;
        }
        for (int j = 0; j < std::min(count, kDirections); ++j) {
            const int k = ((first + j) % kDirections + kDirections) % kDirections;
            const double angle = -kPi + k * step;
            const double t = farthest(z, std::cos(angle), std::sin(angle));
            if (t > outline_[size_t(k)]) outline_[size_t(k)] = t;
        }
    }
}

double ApertureRadii::fraction(double u, double v) const {
    const double distance = std::hypot(u, v);
    if (distance == 0) return 0;
    const double position = (std::atan2(v, u) + kPi) / (2 * kPi) * kDirections;
    const int k = std::min(int(position), kDirections - 1);
    const double f = position - k;
    const double outline = outline_[size_t(k)] * (1 - f) + outline_[size_t((k + 1) % kDirections)] * f;
    return outline > 0 ? std::min(distance / outline, 1.0) : 1.0;
}

}  // namespace filmcomp::kernels
