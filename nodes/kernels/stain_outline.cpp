#include "nodes/kernels/stain_outline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace filmcomp::kernels {
namespace {

using Segment = std::pair<Vec2, Vec2>;

// Slopes this close are one direction: a regular polygon's parallel edges come from different
// sines and cosines and differ in their last bits.
constexpr double kSameSlope = 1e-9;

// The half-open rule of ApertureShape: a segment crosses row y iff (a.y <= y) != (b.y <= y).
bool crosses(const Segment& s, double y) { return (s.first.y <= y) != (s.second.y <= y); }
double crossingAt(const Segment& s, double y) {
    return s.first.x + (y - s.first.y) * (s.second.x - s.first.x) / (s.second.y - s.first.y);
}

// Drops every pair of segments that are each other reversed: under the even-odd rule their
// crossings cancel, and probing either side of one would find the other.
std::vector<Segment> withoutBridges(std::vector<Segment> segments) {
    std::vector<bool> gone(segments.size(), false);
    for (size_t i = 0; i < segments.size(); ++i)
        for (size_t j = i + 1; j < segments.size() && !gone[i]; ++j)
            if (!gone[j] && segments[i].first.x == segments[j].second.x && segments[i].first.y == segments[j].second.y &&
                segments[i].second.x == segments[j].first.x && segments[i].second.y == segments[j].first.y)
                gone[i] = gone[j] = true;
    std::vector<Segment> kept;
    for (size_t i = 0; i < segments.size(); ++i)
        if (!gone[i]) kept.push_back(segments[i]);
    return kept;
}

}  // namespace

size_t StainOutline::updates() const {
    size_t n = 0;
    for (const OutlineEdge& e : edges) n += e.direction >= 0 ? 2 : size_t(e.dy1 - e.dy0);
    return n;
}

ApertureOutline ApertureOutline::fromBezier(const BezierPath& path, double flatness, size_t maxDirections) {
    if (path.points.size() < 3 || path.points.size() % 3 != 0)
        throw std::invalid_argument("ApertureOutline: a Bezier path needs 3 points per segment");
    for (const Vec2& point : path.points)
        if (!std::isfinite(point.x) || !std::isfinite(point.y))
            throw std::invalid_argument("ApertureOutline: non-finite Bezier point");
    // Control points lie within the square [-1, 1]^2, so from a flatness of its diagonal on
    // every cubic is its chord.
    constexpr double kChords = 2.9;
    for (;; flatness = std::min(2 * flatness, kChords)) {
        const std::vector<Vec2> polyline = flattenPath(path, flatness);
        std::vector<Segment> segments;
        for (size_t i = 0; i + 1 < polyline.size(); ++i)
            segments.push_back({{polyline[i].x, -polyline[i].y}, {polyline[i + 1].x, -polyline[i + 1].y}});
        ApertureOutline outline = fromSegments(withoutBridges(std::move(segments)), nullptr);
        if (outline.slopes().size() <= maxDirections || flatness >= kChords) return outline;
    }
}

ApertureOutline ApertureOutline::fromMask(const ApertureMask& mask) {
    // Cell (i, j) covers x in [-1 + 2i/w, -1 + 2(i+1)/w), y (down) in [-1 + 2j/h, -1 + 2(j+1)/h).
    std::vector<Segment> segments;
    std::vector<int> signs;
    const auto at = [&](int i, int j) { return i >= 0 && i < mask.width && mask.inside[size_t(j) * size_t(mask.width) + size_t(i)] != 0; };
    for (int i = 0; i <= mask.width; ++i) {
        const double x = -1.0 + 2.0 * i / mask.width;
        for (int j = 0; j < mask.height;) {
            const bool left = at(i - 1, j), right = at(i, j);
            if (left == right) {
                ++j;
                continue;
            }
            int end = j + 1;
            while (end < mask.height && at(i - 1, end) == left && at(i, end) == right) ++end;
            segments.push_back({{x, -1.0 + 2.0 * j / mask.height}, {x, -1.0 + 2.0 * end / mask.height}});
            signs.push_back(right ? 1 : -1);
            j = end;
        }
    }
    return fromSegments(segments, &signs);
}

ApertureOutline ApertureOutline::fromSegments(const std::vector<Segment>& segments, const std::vector<int>* signs) {
    ApertureOutline out;
    auto slopes = std::make_shared<std::vector<double>>();
    for (size_t k = 0; k < segments.size(); ++k) {
        const Segment& s = segments[k];
        if (s.first.y == s.second.y) continue;  // crosses no row
        int sign;
        if (signs) {
            sign = (*signs)[k];
        } else {
            // Inside to the right iff an odd number of the other edges cross this one's middle row
            // to its right.
            const double y = (s.first.y + s.second.y) / 2, x = crossingAt(s, y);
            int right = 0;
            for (size_t j = 0; j < segments.size(); ++j)
                if (j != k && crosses(segments[j], y) && crossingAt(segments[j], y) > x) ++right;
            sign = right % 2 == 1 ? 1 : -1;
        }
        const Vec2& top = s.first.y < s.second.y ? s.first : s.second;
        const Vec2& bottom = s.first.y < s.second.y ? s.second : s.first;
        const double slope = (bottom.x - top.x) / (bottom.y - top.y);
        int direction = -1;
        if (std::fabs(slope) <= kMaxSlope) {
            const auto same = std::find_if(slopes->begin(), slopes->end(), [&](double d) { return std::fabs(d - slope) <= kSameSlope; });
            direction = int(same - slopes->begin());
            if (same == slopes->end()) slopes->push_back(slope);
        }
        out.edges_.push_back({top.x, top.y, bottom.y, direction >= 0 ? (*slopes)[size_t(direction)] : slope, direction, sign});
    }
    out.slopes_ = std::move(slopes);
    return out;
}

StainOutline ApertureOutline::at(double diameter, bool flipped, size_t maxUpdates) const {
    StainOutline stain;
    stain.slopes = slopes_;
    const double r = diameter / 2;
    std::vector<OutlineEdge> whole;
    size_t updates = 0;
    for (const Edge& e : edges_) {
        double xTop = r * e.xTop, yTop = r * e.yTop, yBottom = r * e.yBottom;
        if (flipped) {
            const double xBottom = xTop + e.slope * (yBottom - yTop);
            xTop = -xBottom;
            const double y = yTop;
            yTop = -yBottom;
            yBottom = -y;
        }
        // Rows dy in (yTop, yBottom], as ApertureShape's half-open rule has it in screen units.
        OutlineEdge edge;
        edge.direction = e.direction;
        edge.dy0 = int(std::floor(yTop)) + 1;
        edge.dy1 = int(std::floor(yBottom)) + 1;
        if (edge.dy0 >= edge.dy1) continue;
        edge.slope = e.slope;
        edge.c = xTop - e.slope * yTop;
        edge.sign = flipped ? -e.sign : e.sign;
        whole.push_back(edge);
        // The exact rows below only add updates: past the budget, the spans win anyway (and a
        // noisy mask's thousands of edges are not examined row by row).
        updates += edge.direction >= 0 ? 2 : size_t(edge.dy1 - edge.dy0);
        if (updates > maxUpdates) return stain;
    }
    // A sheared crossing is within a pixel of the true one, so a span (or a gap between spans)
    // under 2 px could come out reversed: a pixel lit -1 or twice. Such rows, near the corners
    // where the outline turns, take both crossings exactly, row by row. Their number depends on
    // the corners' angles, not on the diameter.
    int top = 0, bottom = 0;
    for (const OutlineEdge& e : whole) top = std::min(top, e.dy0), bottom = std::max(bottom, e.dy1);
    std::vector<std::vector<std::pair<double, size_t>>> rows(size_t(bottom - top));  // crossings by row
    for (size_t k = 0; k < whole.size(); ++k)
        for (int dy = whole[k].dy0; dy < whole[k].dy1; ++dy) rows[size_t(dy - top)].push_back({whole[k].c + whole[k].slope * dy, k});
    std::vector<std::vector<bool>> exact(whole.size());
    for (size_t k = 0; k < whole.size(); ++k) exact[k].assign(size_t(whole[k].dy1 - whole[k].dy0), whole[k].direction < 0);
    for (int dy = top; dy < bottom; ++dy) {
        std::vector<std::pair<double, size_t>>& row = rows[size_t(dy - top)];
        std::sort(row.begin(), row.end());
        for (size_t i = 0; i + 1 < row.size(); ++i)
            if (row[i + 1].first - row[i].first < 2)
                for (size_t k : {row[i].second, row[i + 1].second}) exact[k][size_t(dy - whole[k].dy0)] = true;
    }
    // Each edge as runs of sheared rows and of exact rows (direction -1).
    for (size_t k = 0; k < whole.size(); ++k) {
        const OutlineEdge& e = whole[k];
        for (int dy = e.dy0; dy < e.dy1;) {
            const bool rowByRow = exact[k][size_t(dy - e.dy0)];
            int end = dy + 1;
            while (end < e.dy1 && exact[k][size_t(end - e.dy0)] == rowByRow) ++end;
            OutlineEdge part = e;
            part.dy0 = dy;
            part.dy1 = end;
            if (rowByRow) part.direction = -1;
            stain.edges.push_back(part);
            // A crossing lights from its column or up to the one before it, a pixel off at most.
            for (int y : {dy, end - 1})
                stain.reach = std::max({stain.reach, std::abs(y), int(std::fabs(std::ceil(e.c + e.slope * y))) + 1});
            dy = end;
        }
    }
    return stain;
}

}  // namespace filmcomp::kernels
