#include "nodes/kernels/stain.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace filmcomp::kernels {
const Stain& identityStain() {
    static const Stain identity = stainFromSpans({Span{0, 0, 1, 1.0f}});
    return identity;
}

bool isIdentity(const Stain& s) {
    return s.spans.size() == 1 && s.spans[0].dy == 0 && s.spans[0].x0 == 0 && s.spans[0].x1 == 1 &&
           s.spans[0].weight == 1.0f;
}

namespace {

// The smallest integer x with x * pitch >= c, decided by the very product the sampling rule
// evaluates (a plain ceil(c / pitch) may be off by one after rounding). |c| is clamped to 2
// because the caller clips to the unit square anyway.
int firstSampleAtOrAfter(double c, double pitch) {
    c = std::clamp(c, -2.0, 2.0);
    int x = int(std::ceil(c / pitch));
    while ((x - 1) * pitch >= c) --x;
    while (x * pitch < c) ++x;
    return x;
}

// The largest n with n * pitch <= 1: the last offset whose centre lies in the unit square.
int lastSampleInSquare(double pitch) {
    int n = int(std::floor(1.0 / pitch));
    while ((n + 1) * pitch <= 1.0) ++n;
    while (n * pitch > 1.0) --n;
    return n;
}

}  // namespace

Stain stainFromSpans(std::vector<Span> spans) {
    spans.erase(std::remove_if(spans.begin(), spans.end(),
                               [](const Span& s) { return s.x1 <= s.x0; }),
                spans.end());
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
        return a.dy != b.dy ? a.dy < b.dy : a.x0 < b.x0;
    });
    Stain stain;
    for (const Span& s : spans) {
        stain.reach = std::max({stain.reach, std::abs(s.dy), std::abs(s.x0), std::abs(s.x1 - 1)});
        stain.pixelCount += s.x1 - s.x0;
        stain.weightSum += double(s.x1 - s.x0) * s.weight;
    }
    stain.spans = std::move(spans);
    return stain;
}

Stain rasterizeStain(const ApertureShape& shape, double diameter) {
    if (!(diameter >= 0 && diameter <= kMaxStainDiameter))
        throw std::invalid_argument("rasterizeStain: diameter must be in [0, 2048]");
    if (diameter <= 1) return identityStain();

    const double pitch = 2.0 / diameter;  // one pixel in unit coordinates
    const int limit = lastSampleInSquare(pitch);
    std::vector<Span> spans;
    std::vector<double> crossings;
    for (int dy = -limit; dy <= limit; ++dy) {
        shape.rowCrossings(-dy * pitch, crossings);
        for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
            const int x0 = std::max(firstSampleAtOrAfter(crossings[k], pitch), -limit);
            const int x1 = std::min(firstSampleAtOrAfter(crossings[k + 1], pitch), limit + 1);
            if (x0 >= x1) continue;
            // Intervals of one row are sorted and disjoint, so only the previous span can touch.
            if (!spans.empty() && spans.back().dy == dy && spans.back().x1 == x0)
                spans.back().x1 = x1;
            else
                spans.push_back({dy, x0, x1, 1.0f});
        }
    }
    if (spans.empty()) return identityStain();
    return stainFromSpans(std::move(spans));
}

StainBank::StainBank(const ApertureShape& shape, double maxDiameter, int levels)
    : maxDiameter_(maxDiameter) {
    if (levels < 2) throw std::invalid_argument("StainBank: needs at least 2 levels");
    if (!(maxDiameter >= 0 && maxDiameter <= kMaxStainDiameter))
        throw std::invalid_argument("StainBank: maxDiameter must be in [0, 2048]");
    stains_.resize(size_t(levels));
    for (int level = 0; level < levels; ++level) {
        stains_[size_t(level)] = rasterizeStain(shape, diameter(level));
        maxReach_ = std::max(maxReach_, stains_[size_t(level)].reach);
    }
}

double StainBank::diameter(int level) const {
    return level * maxDiameter_ / (levels() - 1);
}

int StainBank::levelFor(double diameter) const {
    const double position = diameter * (levels() - 1) / maxDiameter_;
    if (!(position > 0)) return 0;  // also NaN, and 0/0 when maxDiameter is 0
    if (position >= levels() - 1) return levels() - 1;
    return int(std::floor(position + 0.5));
}

}  // namespace filmcomp::kernels
