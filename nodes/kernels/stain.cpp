#include "nodes/kernels/stain.h"

#include "nodes/kernels/stain_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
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

constexpr int64_t kQuantaPerOne = 65536;  // weight 1 in quanta

// Weighted pixels of a stain row: {dy, x0, x1, q} with weight q * quantum, q in (0, 2^16].
struct Run {
    int dy, x0, x1;
    int64_t q;
};

// Every pixel of `runs` weighed by the profile at its centre (offset (x, dy) is (x * s, -dy * s)
// in unit coordinates, as both sampling rules place it): q * steps / kProfileSteps quanta,
// rounded half up in integers, so the result is exact on every machine. Equal neighbours are
// merged; pixels that round to 0 are dropped.
std::vector<Run> profiled(const std::vector<Run>& runs, double diameter, const RadialWeights& weights) {
    const double s = 2.0 / diameter;
    std::vector<Run> out;
    for (const Run& run : runs)
        for (int x = run.x0; x < run.x1; ++x) {
            const int64_t steps = weights.profile.steps(weights.radii.fraction(x * s, -run.dy * s));
            const int64_t q = (2 * run.q * steps + kProfileSteps) / (2 * kProfileSteps);
            if (q == 0) continue;
            if (!out.empty() && out.back().dy == run.dy && out.back().x1 == x && out.back().q == q)
                ++out.back().x1;
            else
                out.push_back({run.dy, x, x + 1, q});
        }
    return out;
}

std::vector<Span> spansOf(const std::vector<Run>& runs) {
    std::vector<Span> spans;
    spans.reserve(runs.size());
    for (const Run& r : runs) spans.push_back({r.dy, r.x0, r.x1, float(double(r.q) * kCoverageQuantum)});
    return spans;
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

Stain rasterizeStain(const ApertureShape& shape, double diameter, const RadialWeights* weights) {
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
    if (!weights || weights->profile.isFlat()) return stainFromSpans(std::move(spans));
    std::vector<Run> runs;
    for (const Span& s : spans) runs.push_back({s.dy, s.x0, s.x1, kQuantaPerOne});
    runs = profiled(runs, diameter, *weights);
    return runs.empty() ? identityStain() : stainFromSpans(spansOf(runs));
}

namespace {

// Area coverage by signed-area accumulation, as font rasterisers do it. Pixel cell k of a row is
// [k, k + 1) (k = dx, so x = dx + 1/2 is the pixel's right edge). A piece of a trapezoid side
// inside one cell, of height h and mean x m, adds h * (k + 1 - m), the area between it and the
// cell's right edge, to cell k and the rest of h to cell k + 1: prefix sums along a row then give
// every cell the area right of the left sides minus right of the right sides, i.e. the area
// of the trapezoids in it. Exact for straight sides (the area right of a line in a cell is
// linear in its mean x).
class CoverageRows {
public:
    explicit CoverageRows(int reach) : reach_(reach), rows_(size_t(2 * reach + 1)) {}

    // A side from (x0, y0) to (x1, y1), y0 < y1, in pixel units; sign +1 for a left side (the
    // inside to its right), -1 for a right one.
    void addSide(double x0, double y0, double x1, double y1, double sign) {
        if (!(y1 > y0)) return;
        auto xAt = [&](double y) { return y == y1 ? x1 : x0 + (y - y0) * (x1 - x0) / (y1 - y0); };
        for (int row = int(std::floor(y0)); row < y1; ++row) {
            const double ya = std::max(y0, double(row)), yb = std::min(y1, double(row + 1));
            if (yb > ya) addInRow(row, xAt(ya), ya, xAt(yb), yb, sign);
        }
    }

    // Quantised coverage runs, row by row.
    std::vector<Run> runs() {
        std::vector<Run> out;
        for (int r = 0; r < int(rows_.size()); ++r) {
            std::vector<std::pair<int, double>>& row = rows_[size_t(r)];
            std::sort(row.begin(), row.end());  // by cell, then value: a fixed summation order
            double cover = 0;
            for (size_t i = 0; i < row.size();) {
                const int cell = row[i].first;
                for (; i < row.size() && row[i].first == cell; ++i) cover += row[i].second;
                const int end = i < row.size() ? row[i].first : cell + 1;
                const int64_t q = std::clamp<int64_t>(std::llround(cover / kCoverageQuantum), 0, kQuantaPerOne);
                if (q == 0) continue;
                if (!out.empty() && out.back().dy == r - reach_ && out.back().x1 == cell && out.back().q == q)
                    out.back().x1 = end;
                else
                    out.push_back({r - reach_, cell, end, q});
            }
        }
        return out;
    }

private:
    // A piece of a side within one row; split where it crosses cell boundaries.
    void addInRow(int row, double xa, double ya, double xb, double yb, double sign) {
        std::vector<std::pair<int, double>>& cells = rows_[size_t(row + reach_)];
        auto piece = [&](double x0, double y0, double x1, double y1) {
            const double mean = 0.5 * (x0 + x1);
            const int cell = int(std::floor(mean));
            const double h = sign * (y1 - y0), right = cell + 1 - mean;
            cells.emplace_back(cell, h * right);
            cells.emplace_back(cell + 1, h * (1 - right));
        };
        const double lo = std::min(xa, xb), hi = std::max(xa, xb);
        double x = xa, y = ya;
        const int step = xb > xa ? 1 : -1;
        // The cell boundaries strictly between xa and xb, in the direction of travel.
        for (int k = step > 0 ? int(std::floor(lo)) + 1 : int(std::ceil(hi)) - 1; k > lo && k < hi; k += step) {
            const double yk = ya + (k - xa) * (yb - ya) / (xb - xa);
            piece(x, y, k, yk);
            x = k;
            y = yk;
        }
        piece(x, y, xb, yb);
    }

    int reach_;
    std::vector<std::vector<std::pair<int, double>>> rows_;  // per row: (cell, amount) to prefix-sum
};

}  // namespace

Stain coverageStain(const ApertureShape& shape, double diameter, const RadialWeights* weights) {
    if (!(diameter >= 0 && diameter <= kMaxStainDiameter))
        throw std::invalid_argument("coverageStain: diameter must be in [0, 2048]");
    if (diameter <= 1) return identityStain();  // the whole aperture lies in the source pixel

    const double scale = diameter / 2;  // unit square -> pixels
    CoverageRows rows(int(std::floor(scale + 0.5)) + 1);
    for (const ApertureShape::Trapezoid& t : shape.trapezoids()) {
        // Pixel y runs down: the trapezoid's top is its smaller y.
        const double yTop = 0.5 - t.vTop * scale, yBottom = 0.5 - t.vBottom * scale;
        auto x = [&](double u) { return 0.5 + u * scale; };
        rows.addSide(x(t.leftTop), yTop, x(t.leftBottom), yBottom, +1);
        rows.addSide(x(t.rightTop), yTop, x(t.rightBottom), yBottom, -1);
    }
    std::vector<Run> runs = rows.runs();
    // Weighed before the small-stain rule below, so a profiled stain also grows from the
    // identity continuously.
    if (weights && !weights->profile.isFlat()) runs = profiled(runs, diameter, *weights);

    // An aperture smaller than a pixel leaves the rest of its light in the source pixel.
    int64_t total = 0;
    for (const Run& r : runs) total += r.q * (r.x1 - r.x0);
    if (total < kQuantaPerOne) {
        const int64_t deficit = kQuantaPerOne - total;
        auto centre = std::find_if(runs.begin(), runs.end(), [](const auto& r) { return r.dy == 0 && r.x0 <= 0 && 0 < r.x1; });
        if (centre == runs.end()) {
            runs.push_back({0, 0, 1, deficit});
        } else {
            const Run whole = *centre;
            *centre = {0, 0, 1, whole.q + deficit};
            if (whole.x0 < 0) runs.push_back({0, whole.x0, 0, whole.q});
            if (whole.x1 > 1) runs.push_back({0, 1, whole.x1, whole.q});
        }
    }
    return stainFromSpans(spansOf(runs));
}

StainBank::StainBank(const ApertureShape& shape, double maxDiameter, int levels, StainEdge edge,
                     const StainProfile& profile)
    : maxDiameter_(maxDiameter), edge_(edge) {
    if (levels < 2) throw std::invalid_argument("StainBank: needs at least 2 levels");
    if (!(maxDiameter >= 0 && maxDiameter <= kMaxStainDiameter))
        throw std::invalid_argument("StainBank: maxDiameter must be in [0, 2048]");
    // The outline's distances are measured once for all levels, and only for a profile.
    const std::optional<RadialWeights> weights =
        profile.isFlat() ? std::nullopt : std::optional<RadialWeights>(std::in_place, shape, profile);
    const RadialWeights* w = weights ? &*weights : nullptr;
    stains_.resize(size_t(levels));
    for (int level = 0; level < levels; ++level) {
        stains_[size_t(level)] = edge == StainEdge::Binary ? rasterizeStain(shape, diameter(level), w)
                                                           : coverageStain(shape, diameter(level), w);
        maxReach_ = std::max(maxReach_, stains_[size_t(level)].reach);
    }
}

void StainBank::widenReach(int level, int reach) {
    Stain& stain = stains_.at(size_t(level));
    stain.reach = std::max(stain.reach, reach);
    maxReach_ = std::max(maxReach_, stain.reach);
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

LevelBlend StainBank::blendFor(double diameter) const {
    if (edge_ == StainEdge::Binary) return {levelFor(diameter), 0};
    const double position = diameter * (levels() - 1) / maxDiameter_;
    if (!(position > 0)) return {0, 0};
    if (position >= levels() - 1) return {levels() - 1, 0};
    const int level = int(std::floor(position));
    const float next = float(position - level);
    // A fraction that rounds up to 1 in float is the next level alone.
    return next < 1 ? LevelBlend{level, next} : LevelBlend{level + 1, 0};
}

}  // namespace filmcomp::kernels
