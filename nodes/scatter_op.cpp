#include "nodes/scatter_op.h"

#include "nodes/film_space.h"
#include "nodes/kernels/exact_accumulator.h"
#include "nodes/kernels/reference_splat.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <memory>

namespace filmcomp::nodes {

using kernels::ExactAccumulator;
using kernels::Stain;

bool isIdentity(const Stain& s) {
    return s.spans.size() == 1 && s.spans[0].dy == 0 && s.spans[0].x0 == 0 && s.spans[0].x1 == 1 &&
           s.spans[0].weight == 1.0f;
}

const Stain& identityStain() {
    static const Stain identity = kernels::stainFromSpans({{0, 0, 1, 1.0f}});
    return identity;
}

namespace {

// The accumulator needs finite values; film space is already sanitised by ToFilmSpace, ordinary
// images are sanitised here the same way: NaN contributes nothing, +-Inf the largest float.
float finiteValue(float v) {
    if (std::isnan(v)) return 0.f;
    if (std::isinf(v)) return std::copysign(FLT_MAX, v);
    return v;
}

// One accumulator per thread, reset per tile: its band buffers (~0.7 MB each for a 128-px tile)
// would otherwise be allocated and page-faulted in for every tile.
ExactAccumulator& threadAccumulator(const Box2i& tile, int channels) {
    thread_local std::unique_ptr<ExactAccumulator> acc;
    if (!acc || acc->channels() != channels) acc = std::make_unique<ExactAccumulator>(tile, channels);
    else acc->reset(tile);
    return *acc;
}

}  // namespace

ScatterOp::ScatterOp(const NodeDecl& decl, OrdinaryInput ordinary) : Node(decl), ordinary_(ordinary) {
    NodeParams p(decl);
    energy_ = p.choice("stain", {"binary", "energy"}, "binary") == "energy";
    reference_ = p.choice("quality", {"exact", "reference"}, "exact") == "reference";
}

std::vector<ParamSpec> ScatterOp::scatterParamSpecs(bool withStainMode) {
    std::vector<ParamSpec> specs{{"quality", ParamKind::Enum, "exact",
                                  "exact: span scatter; reference: brute-force splat (test oracle)", false,
                                  {"exact", "reference"}}};
    if (withStainMode)
        specs.push_back({"stain", ParamKind::Enum, "binary",
                         "binary: every covered pixel gets the full value (the paper); energy: value / stain area "
                         "(light conserved)",
                         false, {"binary", "energy"}});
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

void ScatterOp::compute(TileContext& ctx) const {
    const int reach = maxReach();
    if (reach == 0) return ctx.forwardInput(0);
    const Box2i& tile = ctx.tile();
    StainField field;
    field.region = intersect(tile.padded(reach), ctx.inputInfo(0).dataWindow);
    const ImageBuffer src = ctx.input(0, field.region);
    field.perPixel.assign(size_t(field.region.area()), &identityStain());
    stains(ctx, src, field);
    // Simulate only what is called for: if every stain reaching this tile is the source pixel
    // itself, the tile is its input, bit for bit.
    if (std::all_of(field.perPixel.begin(), field.perPixel.end(), [](const Stain* s) { return isIdentity(*s); }))
        return ctx.forwardInput(0);

    const bool normalise = !filmSpace_ && ordinary_ == OrdinaryInput::Normalise;
    const size_t nscatter = scattered_.size();
    const int nacc = int(nscatter) + (normalise ? 1 : 0);
    std::vector<float> values(static_cast<size_t>(nacc));
    // Energy mode spreads a pixel's light over its stain instead of repeating it everywhere.
    auto sourceValues = [&](const float* px, const Stain& stain) {
        const float share = energy_ ? float(1.0 / stain.weightSum) : 1.0f;
        for (size_t k = 0; k < nscatter; ++k) values[k] = finiteValue(px[scattered_[k]]) * share;
        if (normalise) values[nscatter] = share;
    };
    auto forEachSource = [&](auto splat) {
        size_t i = 0;
        for (int y = field.region.y0; y < field.region.y1; ++y)
            for (int x = field.region.x0; x < field.region.x1; ++x, ++i) {
                const Stain& stain = *field.perPixel[i];
                if (stain.spans.empty()) continue;
                sourceValues(src.pixel(x, y), stain);
                splat(x, y, stain);
            }
    };

    std::vector<float> sums(size_t(tile.area()) * size_t(nacc));
    if (!reference_) {
        ExactAccumulator& acc = threadAccumulator(tile, nacc);
        forEachSource([&](int x, int y, const Stain& s) { acc.splat(x, y, s, values.data()); });
        acc.resolve(sums.data(), size_t(nacc), size_t(nacc) * size_t(tile.width()));
    } else {
        std::vector<double> acc(sums.size(), 0.0);
        forEachSource([&](int x, int y, const Stain& s) { kernels::referenceSplat(acc.data(), tile, nacc, x, y, s, values.data()); });
        for (size_t k = 0; k < acc.size(); ++k) sums[k] = float(std::clamp(acc[k], -double(FLT_MAX), double(FLT_MAX)));
    }

    ImageBuffer& out = ctx.output();
    const int nsrc = src.channels();
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const float* sum = sums.data() + (size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0)) * size_t(nacc);
            const float* in = src.pixel(x, y);
            float* o = out.pixel(x, y);
            std::copy(in, in + nsrc, o);  // channels not scattered (Z...) pass through
            // Ordinary images are divided by the coverage that arrived, so flat stays flat at the
            // borders too; a pixel no stain covers (an aperture missing its centre) is 0.
            const float coverage = normalise ? sum[nscatter] : 1.0f;
            for (size_t k = 0; k < nscatter; ++k)
                o[scattered_[k]] = normalise ? (coverage > 0 ? sum[k] / coverage : 0.0f) : sum[k];
        }
}

}  // namespace filmcomp::nodes
