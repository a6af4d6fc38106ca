#include "nodes/kernels/aperture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace filmcomp::kernels {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Flattening tolerance in unit coordinates: 0.01 px at the largest stain (diameter 2048).
constexpr double kFlatness = 1e-5;
// A cubic this deep has been split into 2^16 pieces; only pathological inputs get there.
constexpr int kMaxSubdivision = 16;
// Resolution of the "does the shape have any area" probe; twice the largest stain.
constexpr int kAreaProbe = 4096;

Vec2 lerp(const Vec2& a, const Vec2& b, double t) {
    return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
}

double distanceToLine(const Vec2& p, const Vec2& a, const Vec2& b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double length = std::hypot(dx, dy);
    if (length == 0) return std::hypot(p.x - a.x, p.y - a.y);
    return std::abs((p.x - a.x) * dy - (p.y - a.y) * dx) / length;
}

// Appends the end point of every flat piece of the cubic (p0 is already in `out`), splitting at
// t = 1/2 (de Casteljau) until both control points are within `flatness` of the chord, so the
// polyline hugs rounded blades without wasting edges on straight ones.
void flattenCubic(const Vec2& p0, const Vec2& c0, const Vec2& c1, const Vec2& p1, double flatness, int depth,
                  std::vector<Vec2>& out) {
    const bool flat = distanceToLine(c0, p0, p1) <= flatness && distanceToLine(c1, p0, p1) <= flatness;
    if (flat || depth >= kMaxSubdivision) {
        out.push_back(p1);
        return;
    }
    const Vec2 a = lerp(p0, c0, 0.5), b = lerp(c0, c1, 0.5), c = lerp(c1, p1, 0.5);
    const Vec2 ab = lerp(a, b, 0.5), bc = lerp(b, c, 0.5);
    const Vec2 mid = lerp(ab, bc, 0.5);
    flattenCubic(p0, a, ab, mid, flatness, depth + 1, out);
    flattenCubic(mid, bc, c, p1, flatness, depth + 1, out);
}

}  // namespace

std::vector<Vec2> flattenPath(const BezierPath& path, double flatness) {
    const std::vector<Vec2>& p = path.points;
    std::vector<Vec2> polyline{p.at(0)};
    for (size_t i = 0; i < p.size(); i += 3)
        flattenCubic(p[i], p[i + 1], p[i + 2], p[(i + 3) % p.size()], flatness, 0, polyline);
    return polyline;
}

BezierPath polygonAperture(int blades, double rotationDeg, double roundness) {
    if (blades == 0) return polygonAperture(8, 0.0, 1.0);  // 45-degree arcs: radius within 5e-6
    if (blades < 3) throw std::invalid_argument("polygonAperture: blades must be 0 or >= 3");
    if (!(roundness >= 0 && roundness <= 1))
        throw std::invalid_argument("polygonAperture: roundness must be in [0, 1]");
    if (!std::isfinite(rotationDeg))
        throw std::invalid_argument("polygonAperture: rotation must be finite");

    const double step = 2 * kPi / blades;
    // Control-point distance of the cubic that best matches a circular arc of angle `step`.
    const double arcHandle = 4.0 / 3.0 * std::tan(step / 4);
    auto corner = [&](int k) {
        const double angle = rotationDeg * kPi / 180 + k * step;
        return Vec2{std::cos(angle), std::sin(angle)};
    };
    BezierPath path;
    path.points.reserve(size_t(blades) * 3);
    for (int k = 0; k < blades; ++k) {
        const Vec2 from = corner(k), to = corner(k + 1);
        // Counter-clockwise tangents of the unit circle at both corners.
        const Vec2 fromTangent{-from.y, from.x}, toTangent{-to.y, to.x};
        const Vec2 arcA{from.x + arcHandle * fromTangent.x, from.y + arcHandle * fromTangent.y};
        const Vec2 arcB{to.x - arcHandle * toTangent.x, to.y - arcHandle * toTangent.y};
        path.points.push_back(from);
        path.points.push_back(lerp(lerp(from, to, 1.0 / 3), arcA, roundness));
        path.points.push_back(lerp(lerp(from, to, 2.0 / 3), arcB, roundness));
    }
    return path;
}

ApertureShape ApertureShape::fromBezier(const BezierPath& path) {
    const std::vector<Vec2>& p = path.points;
    if (p.size() < 3 || p.size() % 3 != 0)
        throw std::invalid_argument("ApertureShape: a Bezier path needs 3 points per segment");
    for (const Vec2& point : p)
        if (!std::isfinite(point.x) || !std::isfinite(point.y))
            throw std::invalid_argument("ApertureShape: non-finite Bezier point");

    const std::vector<Vec2> polyline = flattenPath(path, kFlatness);
    std::vector<Segment> boundary;
    boundary.reserve(polyline.size());
    for (size_t i = 0; i + 1 < polyline.size(); ++i)
        boundary.push_back({polyline[i].x, polyline[i].y, polyline[i + 1].x, polyline[i + 1].y});
    ApertureShape shape(boundary);
    if (!shape.hasArea()) throw std::invalid_argument("ApertureShape: the Bezier path has no area");
    return shape;
}

ApertureShape ApertureShape::fromMask(int width, int height, std::vector<uint8_t> inside) {
    if (width <= 0 || height <= 0 || inside.size() != size_t(width) * size_t(height))
        throw std::invalid_argument("ApertureShape: mask size does not match width x height");
    if (std::none_of(inside.begin(), inside.end(), [](uint8_t in) { return in != 0; }))
        throw std::invalid_argument("ApertureShape: the mask is empty");

    // Each row contributes a vertical edge wherever the mask switches between out and in.
    std::vector<Segment> boundary;
    for (int j = 0; j < height; ++j) {
        const double bottom = 1.0 - 2.0 * (j + 1) / height, top = 1.0 - 2.0 * j / height;
        const uint8_t* row = inside.data() + size_t(j) * size_t(width);
        for (int i = 0; i <= width; ++i) {
            const bool left = i > 0 && row[i - 1] != 0;
            const bool right = i < width && row[i] != 0;
            if (left == right) continue;
            const double u = -1.0 + 2.0 * i / width;
            boundary.push_back({u, bottom, u, top});
        }
    }
    return ApertureShape(boundary);
}

ApertureShape::ApertureShape(const std::vector<Segment>& boundary) {
    std::vector<Edge> edges;
    for (const Segment& s : boundary)
        if (s.v0 != s.v1) edges.push_back({s.u0, s.v0, s.v1, (s.u1 - s.u0) / (s.v1 - s.v0)});
    if (edges.empty()) {
        bucketStart_ = {0, 0};
        return;
    }
    vMin_ = edges[0].v0;
    vMax_ = edges[0].v0;
    for (const Edge& e : edges) {
        vMin_ = std::min({vMin_, e.v0, e.v1});
        vMax_ = std::max({vMax_, e.v0, e.v1});
    }
    // About four edges per bucket: a row query then costs a handful of tests.
    const int buckets = int(std::clamp<size_t>(edges.size() / 4, 1, 4096));
    bucketScale_ = buckets / (vMax_ - vMin_);

    // Counting sort into buckets. bucketOf is monotone in v, so an edge crossing row v is stored
    // in bucketOf(v): bucketOf(lo) <= bucketOf(v) <= bucketOf(hi) for lo <= v < hi.
    bucketStart_.assign(size_t(buckets) + 1, 0);
    auto bucketRange = [&](const Edge& e) {
        return std::pair{bucketOf(std::min(e.v0, e.v1)), bucketOf(std::max(e.v0, e.v1))};
    };
    for (const Edge& e : edges) {
        const auto [first, last] = bucketRange(e);
        for (int k = first; k <= last; ++k) ++bucketStart_[size_t(k) + 1];
    }
    for (int k = 0; k < buckets; ++k) bucketStart_[size_t(k) + 1] += bucketStart_[size_t(k)];
    edges_.resize(size_t(bucketStart_.back()));
    std::vector<int> fill(bucketStart_.begin(), bucketStart_.end() - 1);
    for (const Edge& e : edges) {
        const auto [first, last] = bucketRange(e);
        for (int k = first; k <= last; ++k) edges_[size_t(fill[size_t(k)]++)] = e;
    }
    trapezoids_ = decompose(std::move(edges));
}

std::vector<ApertureShape::Trapezoid> ApertureShape::decompose(std::vector<Edge> edges) const {
    // Sorted by where they start in v, the edges one can intersect follow it until one starts
    // above its end.
    auto low = [](const Edge& e) { return std::min(e.v0, e.v1); };
    auto high = [](const Edge& e) { return std::max(e.v0, e.v1); };
    std::sort(edges.begin(), edges.end(), [&](const Edge& a, const Edge& b) { return low(a) < low(b); });

    std::vector<double> events{-1.0, 1.0};
    for (size_t i = 0; i < edges.size(); ++i) {
        const Edge& e = edges[i];
        events.push_back(e.v0);
        events.push_back(e.v1);
        for (const double side : {-1.0, 1.0})
            if (e.dudv != 0) events.push_back(e.v0 + (side - e.u0) / e.dudv);
        for (size_t j = i + 1; j < edges.size() && low(edges[j]) < high(e); ++j) {
            const Edge& f = edges[j];
            if (e.dudv == f.dudv) continue;  // parallel: the order of their crossings never changes
            events.push_back((f.u0 - e.u0 + e.v0 * e.dudv - f.v0 * f.dudv) / (e.dudv - f.dudv));
        }
    }
    const double from = std::max(-1.0, vMin_), to = std::min(1.0, vMax_);
    events.erase(std::remove_if(events.begin(), events.end(), [&](double v) { return !(v >= from && v <= to); }),
                 events.end());
    std::sort(events.begin(), events.end());
    events.erase(std::unique(events.begin(), events.end()), events.end());

    std::vector<Trapezoid> out;
    std::vector<std::pair<double, const Edge*>> crossing;
    for (size_t k = 0; k + 1 < events.size(); ++k) {
        const double bottom = events[k], top = events[k + 1], middle = 0.5 * (bottom + top);
        crossing.clear();
        const int bucket = bucketOf(middle);
        for (const Edge* e = bucketBegin(bucket); e != bucketEnd(bucket); ++e)
            if (e->crosses(middle)) crossing.emplace_back(e->crossingAt(middle), e);
        std::sort(crossing.begin(), crossing.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        // No edge ends and none meets u = +-1 inside the band: clamping is exact there.
        auto at = [](const Edge* e, double v) { return std::clamp(e->crossingAt(v), -1.0, 1.0); };
        for (size_t c = 0; c + 1 < crossing.size(); c += 2) {
            const Edge *left = crossing[c].second, *right = crossing[c + 1].second;
            const Trapezoid t{bottom, top, at(left, bottom), at(left, top), at(right, bottom), at(right, top)};
            if (t.rightBottom > t.leftBottom || t.rightTop > t.leftTop) out.push_back(t);
        }
    }
    return out;
}

int ApertureShape::bucketOf(double v) const {
    const int buckets = int(bucketStart_.size()) - 1;
    return std::clamp(int((v - vMin_) * bucketScale_), 0, buckets - 1);
}

bool ApertureShape::inside(double u, double v) const {
    if (!(std::abs(u) <= 1 && std::abs(v) <= 1)) return false;
    if (!(v >= vMin_ && v < vMax_)) return false;
    // u is inside iff an odd number of crossings lie at or left of it: the same crossings and
    // comparisons as the intervals [c0, c1), [c2, c3), ... of rowCrossings().
    const int bucket = bucketOf(v);
    bool odd = false;
    for (const Edge* e = bucketBegin(bucket); e != bucketEnd(bucket); ++e)
        if (e->crosses(v) && e->crossingAt(v) <= u) odd = !odd;
    return odd;
}

void ApertureShape::rowCrossings(double v, std::vector<double>& out) const {
    out.clear();
    if (!(v >= vMin_ && v < vMax_)) return;
    const int bucket = bucketOf(v);
    for (const Edge* e = bucketBegin(bucket); e != bucketEnd(bucket); ++e)
        if (e->crosses(v)) out.push_back(e->crossingAt(v));
    std::sort(out.begin(), out.end());
}

bool ApertureShape::hasArea() const {
    const double pitch = 2.0 / kAreaProbe;
    auto sample = [&](int i) { return -1.0 + (i + 0.5) * pitch; };
    std::vector<double> crossings;
    for (int j = 0; j < kAreaProbe; ++j) {
        rowCrossings(sample(j), crossings);
        for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
            const double from = crossings[k], to = crossings[k + 1];
            // The first sample at or right of `from`, give or take rounding.
            const double estimate = std::ceil((std::clamp(from, -1.0, 1.0) + 1) / pitch - 0.5);
            const int first = std::clamp(int(estimate), 0, kAreaProbe - 1);
            for (int i = std::max(first - 1, 0); i <= std::min(first + 1, kAreaProbe - 1); ++i)
                if (sample(i) >= from && sample(i) < to) return true;
        }
    }
    return false;
}

}  // namespace filmcomp::kernels
