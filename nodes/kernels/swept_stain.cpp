#include "nodes/kernels/swept_stain.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>

namespace filmcomp::kernels {

namespace {

struct Bounds {
    int dy0 = INT_MAX, dy1 = INT_MIN, x0 = INT_MAX, x1 = INT_MIN;  // [dy0, dy1] x [x0, x1)
};

Bounds boundsOf(const Stain& s) {
    Bounds b;
    for (const Span& span : s.spans) {
        b.dy0 = std::min(b.dy0, span.dy), b.dy1 = std::max(b.dy1, span.dy);
        b.x0 = std::min(b.x0, span.x0), b.x1 = std::max(b.x1, span.x1);
    }
    return b;
}

}  // namespace

Stain sweptStain(const Stain& stain, const Stain& path) {
    if (path.spans.empty()) throw std::invalid_argument("sweptStain: empty path");
    if (path.pixelCount == 1) return stain;
    // Stain weights in quanta: integers, so the sums below are exact whatever their order.
    std::vector<int64_t> quanta;
    for (const Span& s : stain.spans) {
        const double q = double(s.weight) / kCoverageQuantum;
        if (q != std::round(q)) throw std::invalid_argument("sweptStain: a stain weight is not a multiple of the quantum");
        quanta.push_back(int64_t(q));
    }
    for (const Span& s : path.spans)
        if (s.weight != 1.0f) throw std::invalid_argument("sweptStain: path weights must be 1");
    const Bounds a = boundsOf(stain), b = boundsOf(path);
    const int dy0 = a.dy0 + b.dy0, rows = a.dy1 + b.dy1 - dy0 + 1;
    const int x0 = a.x0 + b.x0, width = (a.x1 - 1) + (b.x1 - 1) - x0 + 1;
    // Per row a difference buffer: a stain span laid at one path pixel costs two additions.
    std::vector<int64_t> diff(size_t(rows) * size_t(width + 1), 0);
    for (const Span& p : path.spans)
        for (int px = p.x0; px < p.x1; ++px)
            for (size_t k = 0; k < stain.spans.size(); ++k) {
                const Span& s = stain.spans[k];
                int64_t* row = &diff[size_t(p.dy + s.dy - dy0) * size_t(width + 1)];
                row[s.x0 + px - x0] += quanta[k];
                row[s.x1 + px - x0] -= quanta[k];
            }
    // The mean over the path, rounded to the nearest quantum (halves up); equal neighbours merge.
    const int64_t n = path.pixelCount;
    std::vector<Span> spans;
    for (int r = 0; r < rows; ++r) {
        const int64_t* row = &diff[size_t(r) * size_t(width + 1)];
        int64_t sum = 0;
        for (int x = 0; x < width; ++x) {
            sum += row[x];
            const int64_t q = (2 * sum + n) / (2 * n);
            if (q == 0) continue;
            const float w = float(double(q) * kCoverageQuantum);
            const int dy = dy0 + r, ox = x0 + x;
            if (!spans.empty() && spans.back().dy == dy && spans.back().x1 == ox && spans.back().weight == w)
                ++spans.back().x1;
            else
                spans.push_back({dy, ox, ox + 1, w});
        }
    }
    return stainFromSpans(std::move(spans));
}

}  // namespace filmcomp::kernels
