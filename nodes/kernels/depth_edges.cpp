#include "nodes/kernels/depth_edges.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace filmcomp::kernels {

const std::vector<std::string>& depthEdgeNames() {
    static const std::vector<std::string> names{"none", "nearest", "colour"};
    return names;
}

DepthEdges depthEdgesFromName(const std::string& name) {
    const std::vector<std::string>& names = depthEdgeNames();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::invalid_argument("unknown depth_edges rule '" + name + "'");
    return DepthEdges(it - names.begin());
}

double coverageFromColour(const float* c, const float* near, const float* far, int channels) {
    double along = 0, length2 = 0, scale2 = 0;
    for (int k = 0; k < channels; ++k) {
        const double d = double(near[k]) - far[k];
        along += (double(c[k]) - far[k]) * d;
        length2 += d * d;
        scale2 += double(near[k]) * near[k] + double(far[k]) * far[k];
    }
    // Colours a thousandth apart (relative) cannot tell the surfaces apart; NaN and Inf fail
    // the test too.
    if (!(length2 > 1e-6 * scale2) || !std::isfinite(along / length2)) return NAN;
    return std::clamp(along / length2, 0.0, 1.0);
}

namespace {

double squaredDistance(const float* a, const float* b, int channels) {
    double s = 0;
    for (int k = 0; k < channels; ++k) s += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
    return s;
}

}  // namespace

std::vector<uint32_t> depthSources(DepthEdges rule, const EdgePixels& px) {
    const size_t count = size_t(px.width) * size_t(px.height);
    std::vector<uint32_t> source(count);
    for (size_t i = 0; i < count; ++i) source[i] = uint32_t(i);
    if (rule == DepthEdges::None) return source;
    std::vector<float> colours(count * size_t(px.channels));
    std::vector<uint8_t> known(count, 0);
    const auto colourOf = [&](size_t i) {
        float* c = colours.data() + i * size_t(px.channels);
        if (!known[i]) px.colour(i, c), known[i] = 1;
        return c;
    };
    std::vector<size_t> around;
    around.reserve(9);
    for (int y = 0; y < px.height; ++y)
        for (int x = 0; x < px.width; ++x) {
            const size_t self = size_t(y) * size_t(px.width) + size_t(x);
            if (std::isnan(px.nearness[self])) continue;
            const int top = std::max(y - 1, 0), bottom = std::min(y + 1, px.height - 1);
            const int left = std::max(x - 1, 0), right = std::min(x + 1, px.width - 1);
            // The first nearest and farthest in scan order: the choice must not depend on the box.
            // (NaN compares false: such a neighbour is never chosen.) Hot: once per pixel per
            // tile, and nearly every pixel is no edge, so the neighbours are listed only at one.
            size_t nearest = self, farthest = self;
            for (int ny = top; ny <= bottom; ++ny)
                for (int nx = left; nx <= right; ++nx) {
                    const size_t n = size_t(ny) * size_t(px.width) + size_t(nx);
                    if (px.nearness[n] > px.nearness[nearest]) nearest = n;
                    if (px.nearness[n] < px.nearness[farthest]) farthest = n;
                }
            if (!(std::fabs(px.diameter[nearest] - px.diameter[farthest]) > kEdgeDiameterStep)) continue;
            around.clear();
            for (int ny = top; ny <= bottom; ++ny)
                for (int nx = left; nx <= right; ++nx) {
                    const size_t n = size_t(ny) * size_t(px.width) + size_t(nx);
                    if (!std::isnan(px.nearness[n])) around.push_back(n);
                }
            // A near surface blurrier than the far one covers its edge with its own blur: there
            // its depth is dilated, as by hand in Nuke, so its blur starts at the silhouette.
            if (rule == DepthEdges::Nearest || std::fabs(px.diameter[nearest]) > std::fabs(px.diameter[farthest])) {
                source[self] = uint32_t(nearest);
                continue;
            }
            // Of several neighbours at the same depth, the purest: the one whose colour is
            // farthest from the other surface's (mixed edge pixels lie between the two).
            const auto purest = [&](size_t chosen, size_t other) {
                double best = -1;
                for (size_t n : around)
                    if (px.nearness[n] == px.nearness[chosen]) {
                        const double d = squaredDistance(colourOf(n), colourOf(other), px.channels);
                        if (d > best) best = d, chosen = n;
                    }
                return chosen;
            };
            nearest = purest(nearest, farthest);
            farthest = purest(farthest, nearest);
            double cover = coverageFromColour(colourOf(self), colourOf(nearest), colourOf(farthest), px.channels);
            // Without a colour difference a coverage-weighted depth still says where the pixel
            // lies between the two surfaces; an unweighted one is one of them, and stays.
            if (std::isnan(cover))
                cover = (px.nearness[self] - px.nearness[farthest]) / (px.nearness[nearest] - px.nearness[farthest]);
            if (std::isfinite(cover)) source[self] = uint32_t(cover >= kNearCoverage ? nearest : farthest);
        }
    return source;
}

}  // namespace filmcomp::kernels
