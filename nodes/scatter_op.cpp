#include "nodes/scatter_op.h"

#include "nodes/film_space.h"
#include "nodes/kernels/exact_accumulator.h"
#include "nodes/kernels/reference_splat.h"
#include "nodes/non_finite.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <memory>

namespace filmcomp::nodes {

using kernels::ExactAccumulator;
using kernels::identityStain;
using kernels::isIdentity;
using kernels::Stain;

namespace {

// One accumulator per thread, reset per tile: its band buffers (~0.7 MB each for a 128-px tile)
// would otherwise be allocated and page-faulted in for every tile.
ExactAccumulator& threadAccumulator(const Box2i& tile, int channels) {
    thread_local std::unique_ptr<ExactAccumulator> acc;
    if (!acc || acc->channels() != channels) acc = std::make_unique<ExactAccumulator>(tile, channels);
    else acc->reset(tile);
    return *acc;
}

}  // namespace

ScatterOp::ScatterOp(const NodeParams& params, OrdinaryInput ordinary)
    : Node(params.decl()),
      ordinary_(ordinary),
      energy_(ordinary == OrdinaryInput::Normalise && params.string("stain") == "energy"),
      quality_(params.string("quality")),
      reference_(quality_ == "reference") {}

std::vector<ParamSpec> ScatterOp::scatterParamSpecs(OrdinaryInput ordinary, const std::string& qualityDoc,
                                                    const std::vector<std::string>& moreQualities) {
    std::vector<std::string> qualities{"exact", "reference"};
    qualities.insert(qualities.end(), moreQualities.begin(), moreQualities.end());
    std::vector<ParamSpec> specs{ParamSpec::choice("quality", std::move(qualities), "exact", qualityDoc)};
    if (ordinary == OrdinaryInput::Normalise)
        specs.push_back(ParamSpec::choice("stain", {"binary", "energy"}, "binary",
                                          "binary: every covered pixel gets the full value (the paper); energy: "
                                          "value / stain area (light conserved)"));
    return specs;
}

void ScatterOp::resolveChannels(const ImageInfo& input, const std::vector<std::string>& keepChannels) {
    scattered_.clear();
    filmSpace_ = isFilmSpace(input);
    if (filmSpace_) {
        for (const std::string& name : filmWeightedChannels(input)) scattered_.push_back(input.channelIndex(name));
    } else {
        for (size_t c = 0; c < input.channels.size(); ++c)
            if (std::find(keepChannels.begin(), keepChannels.end(), input.channels[c]) == keepChannels.end())
                scattered_.push_back(int(c));
    }
    if (int(scattered_.size()) + 1 > ExactAccumulator::kMaxChannels)
        fail("too many channels to scatter (at most " + std::to_string(ExactAccumulator::kMaxChannels - 1) + ")");
}

Box2i ScatterOp::inputRegion(size_t, const Box2i& tile) const { return tile.padded(maxReach()); }

void ScatterOp::scanInput(PrepareContext& ctx, size_t slot, const std::function<void(const float* pixel)>& visit) {
    constexpr int kBandRows = 256;
    const Box2i window = ctx.inputInfo(slot).dataWindow;
    for (int y = window.y0; y < window.y1; y += kBandRows) {
        const ImageBuffer band = ctx.input(slot, {window.x0, y, window.x1, std::min(y + kBandRows, window.y1)});
        const size_t stride = size_t(band.channels());
        for (size_t i = 0; i < band.pixelCount(); ++i) visit(band.data() + i * stride);
    }
}

// Channel layout of the accumulators: the scattered channels, then the coverage weight when the
// result is normalised, then (with occlusion layers) the light coverage sum of 1 / stain area.
struct ScatterOp::Layout {
    size_t scattered = 0;
    int accumulated = 0;
    bool normalise = false;
    int opacity = -1;  // index of the light coverage channel, -1 without layers
};

ScatterOp::SourceGroups ScatterOp::groupSources(const StainField& field, const Box2i& tile) {
    constexpr int kShifts = StainField::kMaxScaleShift + 1;
    SourceGroups groups(size_t(field.layers * kShifts));
    size_t i = 0;
    for (int y = field.region.y0; y < field.region.y1; ++y)
        for (int x = field.region.x0; x < field.region.x1; ++x, ++i) {
            const Stain& stain = *field.perPixel[i];
            if (stain.spans.empty()) continue;
            const int shift = field.scaleShift.empty() ? 0 : field.scaleShift[i];
            // A coarse stain lands up to a cell away and is read back bilinearly: 2 cells more.
            const int reach = shift == 0 ? stain.reach : (stain.reach + 2) << shift;
            if (intersect(Box2i{x, y, x + 1, y + 1}.padded(reach), tile).empty()) continue;
            const int layer = field.layers > 1 ? field.layer[i] : 0;
            groups[size_t(layer * kShifts + shift)].push_back(uint32_t(i));
        }
    return groups;
}

std::vector<float> ScatterOp::accumulate(const StainField& field, const ImageBuffer& src, const Box2i& box, int shift,
                                         const std::vector<uint32_t>& sources, const Layout& layout) const {
    std::vector<float> values(static_cast<size_t>(layout.accumulated));
    // Energy mode spreads a pixel's light over its stain instead of repeating it everywhere; a
    // coarse cell stands for 4^shift pixels.
    auto sourceValues = [&](const float* px, const Stain& stain) {
        const float share = energy_ ? float(1.0 / (stain.weightSum * double(1 << (2 * shift)))) : 1.0f;
        NonFiniteSanitiser sanitiser;  // counted once per pixel in compute(), not per tile it reaches
        for (size_t k = 0; k < layout.scattered; ++k) values[k] = sanitiser.finite(px[scattered_[k]]) * share;
        if (layout.normalise) values[layout.scattered] = share;
        if (layout.opacity >= 0) values[size_t(layout.opacity)] = float(1.0 / (stain.weightSum * double(1 << (2 * shift))));
    };
    const int width = field.region.width();
    auto forEachSource = [&](auto splat) {
        for (uint32_t i : sources) {
            const int x = field.region.x0 + int(i) % width, y = field.region.y0 + int(i) / width;
            const Stain& stain = *field.perPixel[i];
            sourceValues(src.pixel(x, y), stain);
            splat(x >> shift, y >> shift, stain);  // arithmetic shift: floor, negative coordinates too
        }
    };
    const size_t nacc = size_t(layout.accumulated);
    std::vector<float> sums(size_t(box.area()) * nacc);
    if (!reference_) {
        ExactAccumulator& acc = threadAccumulator(box, layout.accumulated);
        forEachSource([&](int x, int y, const Stain& s) { acc.splat(x, y, s, values.data()); });
        acc.resolve(sums.data(), nacc, nacc * size_t(box.width()));
    } else {
        std::vector<double> acc(sums.size(), 0.0);
        forEachSource([&](int x, int y, const Stain& s) {
            kernels::referenceSplat(acc.data(), box, layout.accumulated, x, y, s, values.data());
        });
        for (size_t k = 0; k < acc.size(); ++k) sums[k] = float(std::clamp(acc[k], -double(FLT_MAX), double(FLT_MAX)));
    }
    return sums;
}

namespace {

// The coarse cells (of 2^shift pixels) that bilinear upsampling of `tile` reads.
Box2i coarseBox(const Box2i& tile, int shift) {
    const int s = 1 << shift;
    auto floorDiv = [s](int v) { return v >= 0 ? v / s : -((-v + s - 1) / s); };
    return {floorDiv(tile.x0) - 1, floorDiv(tile.y0) - 1, floorDiv(tile.x1 - 1) + 2, floorDiv(tile.y1 - 1) + 2};
}

// Adds the bilinear upsampling of coarse sums (over `coarse`, cells of 2^shift pixels, centres at
// (c + 0.5) * 2^shift) to the full-resolution sums of `tile`.
void addUpsampled(std::vector<float>& sums, const Box2i& tile, const std::vector<float>& coarseSums,
                  const Box2i& coarse, int shift, size_t nacc) {
    const double s = double(1 << shift);
    auto cellAndFraction = [s](int x, int& cell, float& f) {
        const double u = (x + 0.5) / s - 0.5;
        cell = int(std::floor(u));
        f = float(u - cell);
    };
    for (int y = tile.y0; y < tile.y1; ++y) {
        int cy;
        float fy;
        cellAndFraction(y, cy, fy);
        for (int x = tile.x0; x < tile.x1; ++x) {
            int cx;
            float fx;
            cellAndFraction(x, cx, fx);
            const size_t row0 = size_t(cy - coarse.y0) * size_t(coarse.width()), row1 = row0 + size_t(coarse.width());
            const size_t c0 = size_t(cx - coarse.x0), c1 = c0 + 1;
            const float* a = coarseSums.data() + (row0 + c0) * nacc;
            const float* b = coarseSums.data() + (row0 + c1) * nacc;
            const float* c = coarseSums.data() + (row1 + c0) * nacc;
            const float* d = coarseSums.data() + (row1 + c1) * nacc;
            float* out = sums.data() + (size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0)) * nacc;
            for (size_t k = 0; k < nacc; ++k)
                out[k] += (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
        }
    }
}

}  // namespace

std::vector<float> ScatterOp::accumulateLayer(const StainField& field, const ImageBuffer& src, const Box2i& tile,
                                              const SourceGroups& groups, int layer, const Layout& layout) const {
    constexpr int kShifts = StainField::kMaxScaleShift + 1;
    std::vector<float> sums = accumulate(field, src, tile, 0, groups[size_t(layer * kShifts)], layout);
    for (int shift = 1; shift < kShifts; ++shift) {
        const std::vector<uint32_t>& sources = groups[size_t(layer * kShifts + shift)];
        if (sources.empty()) continue;
        const Box2i coarse = coarseBox(tile, shift);
        addUpsampled(sums, tile, accumulate(field, src, coarse, shift, sources, layout), coarse, shift,
                     size_t(layout.accumulated));
    }
    return sums;
}

void ScatterOp::compute(TileContext& ctx) const {
    const int reach = maxReach();
    const Box2i& tile = ctx.tile();
    StainField field;
    field.region = intersect(tile.padded(reach), ctx.inputInfo(0).dataWindow);
    const ImageBuffer src = ctx.input(0, field.region);
    // The accumulator needs finite values. Film space is sanitised already (ToFilmSpace); here the
    // same policy holds for ordinary images, counted for the tile's own pixels. A tile holding
    // such values is never passed through, so the result cannot depend on the tiling.
    NonFiniteSanitiser sanitiser;
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x)
            for (int c : scattered_) sanitiser.finite(src.pixel(x, y)[c]);
    sanitiser.report(ctx);
    const bool clean = sanitiser.replaced() == 0;
    if (reach == 0 && clean) return ctx.forwardInput(0);
    field.perPixel.assign(size_t(field.region.area()), &identityStain());
    if (reach > 0) stains(ctx, src, field);
    // Simulate only what is called for: if every stain reaching this tile is the source pixel
    // itself, the tile is its input, bit for bit.
    const bool allFull = std::all_of(field.scaleShift.begin(), field.scaleShift.end(), [](uint8_t k) { return k == 0; });
    if (clean && allFull &&
        std::all_of(field.perPixel.begin(), field.perPixel.end(), [](const Stain* s) { return isIdentity(*s); }))
        return ctx.forwardInput(0);

    Layout layout;
    layout.normalise = !filmSpace_ && ordinary_ == OrdinaryInput::Normalise;
    layout.scattered = scattered_.size();
    layout.accumulated = int(layout.scattered) + (layout.normalise ? 1 : 0);
    const size_t nacc = size_t(layout.accumulated);  // floats per pixel of the composited sums
    if (field.layers > 1) layout.opacity = layout.accumulated++;
    const size_t nlayer = size_t(layout.accumulated);  // of one layer's sums

    const SourceGroups groups = groupSources(field, tile);
    std::vector<float> sums;
    if (field.layers <= 1) {
        sums = accumulateLayer(field, src, tile, groups, 0, layout);
    } else {
        // Front to back: each layer adds what its visibility lets through, then hides what is
        // behind it by its opacity. The order and arithmetic per pixel are fixed: tiling cannot
        // change a bit.
        const size_t pixels = size_t(tile.area());
        sums.assign(pixels * nacc, 0.0f);
        std::vector<float> visibility(pixels, 1.0f);
        constexpr int kShifts = StainField::kMaxScaleShift + 1;
        for (int layer = field.layers - 1; layer >= 0; --layer) {
            // A layer no source of reaches this tile adds nothing and hides nothing.
            bool reached = false;
            for (int shift = 0; shift < kShifts; ++shift) reached |= !groups[size_t(layer * kShifts + shift)].empty();
            if (!reached) continue;
            const std::vector<float> part = accumulateLayer(field, src, tile, groups, layer, layout);
            for (size_t p = 0; p < pixels; ++p) {
                const float* a = part.data() + p * nlayer;
                float* r = sums.data() + p * nacc;
                const float opacity = std::min(1.0f, a[layout.opacity]);
                const float visible = visibility[p];
                if (layout.normalise) {
                    // Ordinary images: each layer's own average, weighted by what is seen of it.
                    const float coverage = a[layout.scattered];
                    if (coverage > 0)
                        for (size_t k = 0; k < layout.scattered; ++k) r[k] += visible * opacity * a[k] / coverage;
                    r[layout.scattered] += visible * opacity;
                } else {
                    for (size_t k = 0; k < layout.scattered; ++k) r[k] += visible * a[k];
                }
                visibility[p] = visible * (1 - opacity);
            }
        }
    }

    ImageBuffer& out = ctx.output();
    const int nsrc = src.channels();
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const float* sum = sums.data() + (size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0)) * nacc;
            const float* in = src.pixel(x, y);
            float* o = out.pixel(x, y);
            std::copy(in, in + nsrc, o);  // channels not scattered (Z...) pass through
            // Ordinary images are divided by the coverage that arrived, so flat stays flat at the
            // borders too; a pixel no stain covers (an aperture missing its centre) is 0.
            const float coverage = layout.normalise ? sum[layout.scattered] : 1.0f;
            for (size_t k = 0; k < layout.scattered; ++k)
                o[scattered_[k]] = layout.normalise ? (coverage > 0 ? sum[k] / coverage : 0.0f) : sum[k];
        }
}

}  // namespace filmcomp::nodes
