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

// One accumulator per thread and channel count, reset per tile: its band buffers (~0.7 MB each
// for a 128-px tile) would otherwise be allocated and page-faulted in for every tile, and a
// per-colour scatter's passes differ in their channel counts.
ExactAccumulator& threadAccumulator(const Box2i& tile, int channels) {
    thread_local std::unique_ptr<ExactAccumulator> accs[ExactAccumulator::kMaxChannels + 1];
    // Out of range: the constructor refuses it.
    std::unique_ptr<ExactAccumulator>& acc = accs[std::clamp(channels, 0, ExactAccumulator::kMaxChannels)];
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

void ScatterOp::resolveChannels(ScatterPlan& plan, const ImageInfo& input,
                                const std::vector<std::string>& keepChannels) const {
    plan.scattered.clear();
    plan.filmSpace = isFilmSpace(input);
    if (plan.filmSpace) {
        for (const std::string& name : filmWeightedChannels(input)) plan.scattered.push_back(input.channelIndex(name));
    } else {
        for (size_t c = 0; c < input.channels.size(); ++c)
            if (std::find(keepChannels.begin(), keepChannels.end(), input.channels[c]) == keepChannels.end())
                plan.scattered.push_back(int(c));
    }
    if (int(plan.scattered.size()) + 1 > ExactAccumulator::kMaxChannels)
        fail("too many channels to scatter (at most " + std::to_string(ExactAccumulator::kMaxChannels - 1) + ")");
}

ReachGrid::ReachGrid(const Box2i& window)
    : window_(window),
      columns_((window.width() + kCell - 1) / kCell),
      measure_(size_t(columns_) * size_t((window.height() + kCell - 1) / kCell), -INFINITY),
      finite_(measure_.size(), 1) {}

void ReachGrid::add(int x, int y, double measure, bool finite) {
    if (!window_.contains(x, y)) return;  // not a source (depth beyond the image)
    const size_t cell = size_t((y - window_.y0) / kCell) * size_t(columns_) + size_t((x - window_.x0) / kCell);
    if (measure > measure_[cell]) measure_[cell] = measure;
    if (!finite) finite_[cell] = 0;
}

void ReachGrid::resolve(const std::function<CellStains(double)>& describe) {
    cells_.resize(measure_.size());
    for (size_t i = 0; i < measure_.size(); ++i) {
        if (measure_[i] > -INFINITY) cells_[i] = describe(measure_[i]);
        cells_[i].identity = cells_[i].identity && finite_[i];
    }
}

template <class Fn>
void ReachGrid::forEachCell(const Box2i& box, Fn fn) const {
    const Box2i clip = intersect(box, window_);
    if (clip.empty()) return;
    for (int row = (clip.y0 - window_.y0) / kCell; window_.y0 + row * kCell < clip.y1; ++row)
        for (int column = (clip.x0 - window_.x0) / kCell; window_.x0 + column * kCell < clip.x1; ++column) {
            const int x = window_.x0 + column * kCell, y = window_.y0 + row * kCell;
            fn(size_t(row) * size_t(columns_) + size_t(column), intersect(Box2i{x, y, x + kCell, y + kCell}, window_));
        }
}

Box2i ReachGrid::sourcesReaching(const Box2i& tile, int maxReach) const {
    // Of each cell, only the pixels within its reach of the tile.
    Box2i sources = tile;
    forEachCell(tile.padded(maxReach), [&](size_t i, const Box2i& cell) {
        const Box2i reaching = intersect(cell, tile.padded(cells_[i].reach));
        if (!reaching.empty()) sources = unite(sources, reaching);
    });
    return sources;
}

bool ReachGrid::identityOver(const Box2i& tile, int maxReach) const {
    bool identity = true;
    forEachCell(tile.padded(maxReach), [&](size_t i, const Box2i& cell) {
        if (!intersect(cell, tile.padded(cells_[i].reach)).empty()) identity = identity && cells_[i].identity;
    });
    return identity;
}

Box2i ScatterOp::inputRegion(size_t, const Box2i& tile, const Plan& plan) const {
    const ScatterPlan& p = planAs<ScatterPlan>(plan);
    return p.cells.empty() ? tile.padded(p.reach) : p.cells.sourcesReaching(tile, p.reach);
}

// Only where the op's analysis saw every source reaching the tile: their stains are the pixels
// themselves and their values finite (compute() would replace others).
int ScatterOp::identityInput(const Box2i& tile, const Plan& plan) const {
    const ScatterPlan& p = planAs<ScatterPlan>(plan);
    return !p.cells.empty() && p.cells.identityOver(tile, p.reach) ? 0 : -1;
}

bool ScatterOp::scatteredFinite(const ScatterPlan& plan, const float* pixel) {
    for (int c : plan.scattered)
        if (!std::isfinite(pixel[c])) return false;
    return true;
}

void ScatterOp::scanInput(PrepareContext& ctx, size_t slot,
                          const std::function<void(int x, int y, const float* pixel)>& visit) {
    constexpr int kBandRows = 256;
    const Box2i window = ctx.inputInfo(slot).dataWindow;
    for (int y = window.y0; y < window.y1; y += kBandRows) {
        ctx.checkCancelled();
        const ImageBuffer band = ctx.input(slot, {window.x0, y, window.x1, std::min(y + kBandRows, window.y1)});
        const float* px = band.data();
        for (int by = band.box().y0; by < band.box().y1; ++by)
            for (int bx = band.box().x0; bx < band.box().x1; ++bx, px += band.channels()) visit(bx, by, px);
    }
}

// Channel layout of the accumulators: the scattered channels, then the coverage weight when the
// result is normalised, then (with occlusion layers) the light coverage sum of 1 / stain area.
struct ScatterOp::Layout {
    std::vector<int> channels;  // the input channels scattered
    size_t scattered = 0;       // how many
    int accumulated = 0;  // floats per pixel of one layer's sums
    int composited = 0;   // of the sums all layers make together (no light coverage channel)
    bool normalise = false;
    int opacity = -1;  // index of the light coverage channel, -1 without layers
};

ScatterOp::SourceGroups ScatterOp::groupSources(const StainField& field, const Box2i& tile) {
    SourceGroups groups(size_t(field.layers * StainField::kResolutions));
    size_t i = 0;
    for (int y = field.region.y0; y < field.region.y1; ++y)
        for (int x = field.region.x0; x < field.region.x1; ++x, ++i) {
            const Stain& stain = *field.perPixel[i];
            if (stain.spans.empty()) continue;
            const int shift = field.scaleShift.empty() ? 0 : field.scaleShift[i];
            // A coarse stain lands up to a cell away and is read back bilinearly: 2 cells more.
            const int stainReach = field.blend.empty() || !field.blend[i].next
                                       ? stain.reach
                                       : std::max(stain.reach, field.blend[i].next->reach);
            const int reach = shift == 0 ? stainReach : (stainReach + 2) << shift;
            if (intersect(Box2i{x, y, x + 1, y + 1}.padded(reach), tile).empty()) continue;
            const int layer = field.layers > 1 ? field.layer[i] : 0;
            groups[size_t(layer * StainField::kResolutions + shift)].push_back(uint32_t(i));
        }
    return groups;
}

std::vector<float> ScatterOp::accumulate(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                         const Box2i& box, int shift, const std::vector<uint32_t>& sources,
                                         const Layout& layout) const {
    std::vector<float> values(static_cast<size_t>(layout.accumulated));
    // Energy mode spreads a pixel's light over its stain instead of repeating it everywhere; a
    // coarse cell stands for 4^shift pixels. `fraction`: of the light through this stain (a
    // blend's part; exactly 1 otherwise, so unblended values are those of a plain scatter).
    auto sourceValues = [&](const float* px, const Stain& stain, double fraction) {
        const double coverage = fraction / (stain.weightSum * double(1 << (2 * shift)));
        const float share = float(energy_ ? coverage : fraction);
        NonFiniteSanitiser sanitiser;  // counted once per pixel in compute(), not per tile it reaches
        for (size_t k = 0; k < layout.scattered; ++k) values[k] = sanitiser.finite(px[layout.channels[k]]) * share;
        if (layout.normalise) values[layout.scattered] = share;
        if (layout.opacity >= 0) values[size_t(layout.opacity)] = float(coverage);
    };
    const int width = field.region.width();
    auto forEachSource = [&](auto splat) {
        // Large stains make a tile take seconds: a cancelled render stops within a few thousand.
        constexpr size_t kSourcesBetweenChecks = 4096;
        for (size_t n = 0; n < sources.size(); ++n) {
            if (n % kSourcesBetweenChecks == 0) ctx.checkCancelled();
            const uint32_t i = sources[n];
            const int x = field.region.x0 + int(i) % width, y = field.region.y0 + int(i) / width;
            const Stain& stain = *field.perPixel[i];
            const StainField::Blend blend = field.blend.empty() ? StainField::Blend{} : field.blend[i];
            // Arithmetic shift: floor, negative coordinates too.
            sourceValues(src.pixel(x, y), stain, blend.next ? 1.0 - double(blend.fraction) : 1.0);
            splat(x >> shift, y >> shift, stain, field.outline.empty() ? nullptr : field.outline[i]);
            if (!blend.next) continue;
            sourceValues(src.pixel(x, y), *blend.next, blend.fraction);
            splat(x >> shift, y >> shift, *blend.next, nullptr);
        }
    };
    const size_t nacc = size_t(layout.accumulated);
    std::vector<float> sums(size_t(box.area()) * nacc);
    if (!reference_) {
        ExactAccumulator& acc = threadAccumulator(box, layout.accumulated);
        forEachSource([&](int x, int y, const Stain& s, const kernels::StainOutline* outline) {
            if (outline) acc.splatOutline(x, y, *outline, values.data());
            else acc.splat(x, y, s, values.data());
        });
        acc.resolve(sums.data(), nacc, nacc * size_t(box.width()));
    } else {
        std::vector<double> acc(sums.size(), 0.0);
        // The reference splats the stain's spans: outlines are quality: fast's alone.
        forEachSource([&](int x, int y, const Stain& s, const kernels::StainOutline*) {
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
    return {floorDiv(tile.x0, s) - 1, floorDiv(tile.y0, s) - 1, floorDiv(tile.x1 - 1, s) + 2, floorDiv(tile.y1 - 1, s) + 2};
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

std::vector<float> ScatterOp::accumulateLayer(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                              const Box2i& tile, const SourceGroups& groups, int layer,
                                              const Layout& layout) const {
    std::vector<float> sums = accumulate(ctx, field, src, tile, 0, groups[size_t(layer * StainField::kResolutions)], layout);
    for (int shift = 1; shift < StainField::kResolutions; ++shift) {
        const std::vector<uint32_t>& sources = groups[size_t(layer * StainField::kResolutions + shift)];
        if (sources.empty()) continue;
        const Box2i coarse = coarseBox(tile, shift);
        addUpsampled(sums, tile, accumulate(ctx, field, src, coarse, shift, sources, layout), coarse, shift,
                     size_t(layout.accumulated));
    }
    return sums;
}

std::vector<float> ScatterOp::compositeLayers(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                              const Box2i& tile, const SourceGroups& groups,
                                              const Layout& layout) const {
    if (field.layers <= 1) return accumulateLayer(ctx, field, src, tile, groups, 0, layout);
    // Front to back: each layer adds what its visibility lets through, then hides what is behind
    // it by its opacity. The order and arithmetic per pixel are fixed: tiling cannot change a bit.
    const size_t nacc = size_t(layout.composited);
    const size_t nlayer = size_t(layout.accumulated);
    const size_t pixels = size_t(tile.area());
    std::vector<float> sums(pixels * nacc, 0.0f);
    std::vector<float> visibility(pixels, 1.0f);
    for (int layer = field.layers - 1; layer >= 0; --layer) {
        // A layer no source of reaches this tile adds nothing and hides nothing.
        bool reached = false;
        for (int shift = 0; shift < StainField::kResolutions; ++shift) reached |= !groups[size_t(layer * StainField::kResolutions + shift)].empty();
        if (!reached) continue;
        const std::vector<float> part = accumulateLayer(ctx, field, src, tile, groups, layer, layout);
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
    return sums;
}

ScatterOp::Layout ScatterOp::layoutOf(std::vector<int> channels, bool normalise, const StainField& field) {
    Layout layout;
    layout.channels = std::move(channels);
    layout.scattered = layout.channels.size();
    layout.normalise = normalise;
    layout.composited = int(layout.scattered) + (normalise ? 1 : 0);
    layout.accumulated = layout.composited;
    if (field.layers > 1) layout.opacity = layout.accumulated++;
    return layout;
}

void ScatterOp::resolve(TileContext& ctx, const std::vector<float>& sums, const Layout& layout) {
    const Box2i& tile = ctx.tile();
    const size_t nacc = size_t(layout.composited);
    ImageBuffer& out = ctx.output();
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const float* sum = sums.data() + (size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0)) * nacc;
            float* o = out.pixel(x, y);
            // Ordinary images are divided by the coverage that arrived, so flat stays flat at the
            // borders too; a pixel no stain covers (an aperture missing its centre) is 0.
            const float coverage = layout.normalise ? sum[layout.scattered] : 1.0f;
            for (size_t k = 0; k < layout.scattered; ++k)
                o[layout.channels[k]] = layout.normalise ? (coverage > 0 ? sum[k] / coverage : 0.0f) : sum[k];
        }
}

// Film-space values are L * F(I), normalised downstream by dividing by L. Each colour's light
// arrives with its own L (its pass's stains), so a colour over its own L is its exposure; they
// are put over one common L, their luminance mix, so FromFilmSpace's single division gives each
// colour its own. Where a colour's stains brought no light (L_c = 0: outside its rim) it is 0.
// The channels other than R and B (G, A) come with the G pass's L.
void ScatterOp::resolveFilmColours(TileContext& ctx, const ScatterPlan& plan, const std::vector<float> (&sums)[3],
                                   const Layout (&layouts)[3]) {
    const Box2i& tile = ctx.tile();
    ImageBuffer& out = ctx.output();
    size_t lum[3];  // where each pass holds film.L
    for (size_t c = 0; c < 3; ++c)
        lum[c] = size_t(std::find(layouts[c].channels.begin(), layouts[c].channels.end(), plan.luminance) -
                        layouts[c].channels.begin());
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const size_t p = size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0);
            const float* sum[3];
            float l[3];
            for (size_t c = 0; c < 3; ++c) {
                sum[c] = sums[c].data() + p * size_t(layouts[c].composited);
                l[c] = sum[c][lum[c]];
            }
            const float mixed = float(kPaperLuminance[0] * l[0] + kPaperLuminance[1] * l[1] + kPaperLuminance[2] * l[2]);
            float* o = out.pixel(x, y);
            for (size_t c = 0; c < 3; ++c)
                for (size_t k = 0; k < layouts[c].scattered; ++k)
                    if (k != lum[c]) o[layouts[c].channels[k]] = l[c] > 0 ? float(double(sum[c][k]) * mixed / l[c]) : 0.0f;
            o[plan.luminance] = mixed;
        }
}

void ScatterOp::scatterPerColour(ScatterPlan& plan, const ImageInfo& input, const std::string& why) const {
    const auto scattered = [&](const char* name) {
        const int c = input.channelIndex(name);
        return c >= 0 && std::find(plan.scattered.begin(), plan.scattered.end(), c) != plan.scattered.end() ? c : -1;
    };
    plan.rgb = {scattered("R"), scattered("G"), scattered("B")};
    plan.luminance = plan.filmSpace ? scattered(kFilmLuminance) : -1;
    if (plan.rgb[0] < 0 || plan.rgb[1] < 0 || plan.rgb[2] < 0 || (plan.filmSpace && plan.luminance < 0))
        fail(why + " scatters R, G and B through their own stains: the input has no R, G and B channels to scatter");
    plan.perColour = true;
}

void ScatterOp::compute(TileContext& ctx, const Plan& opPlan) const {
    const ScatterPlan& plan = planAs<ScatterPlan>(opPlan);
    const Box2i& tile = ctx.tile();
    const Box2i region = intersect(inputRegion(0, tile, plan), ctx.inputInfo(0).dataWindow);
    const ImageBuffer src = ctx.input(0, region);
    // The accumulator needs finite values. Film space is sanitised already (ToFilmSpace); here the
    // same policy holds for ordinary images, counted for the tile's own pixels. A tile holding
    // such values is never passed through, so the result cannot depend on the tiling.
    NonFiniteSanitiser sanitiser;
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x)
            for (int c : plan.scattered) sanitiser.finite(src.pixel(x, y)[c]);
    sanitiser.report(ctx);
    const bool clean = sanitiser.replaced() == 0;
    if (plan.reach == 0 && clean) return ctx.forwardInput(0);
    const int passes = plan.perColour ? 3 : 1;
    StainField fields[3];
    // Simulate only what is called for: if every stain reaching this tile is the source pixel
    // itself, the tile is its input, bit for bit.
    bool identity = clean;
    for (int pass = 0; pass < passes; ++pass) {
        StainField& field = fields[pass];
        field.region = region;
        field.colour = plan.perColour ? pass : -1;
        field.perPixel.assign(size_t(region.area()), &identityStain());
        if (plan.reach > 0) stains(ctx, opPlan, src, field);
        identity = identity &&
                   std::all_of(field.scaleShift.begin(), field.scaleShift.end(), [](uint8_t k) { return k == 0; }) &&
                   std::all_of(field.blend.begin(), field.blend.end(), [](const StainField::Blend& b) { return !b.next; }) &&
                   std::all_of(field.perPixel.begin(), field.perPixel.end(), [](const Stain* s) { return isIdentity(*s); });
    }
    if (identity) return ctx.forwardInput(0);

    // Channels not scattered (Z...) pass through.
    ImageBuffer& out = ctx.output();
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) std::copy(src.pixel(x, y), src.pixel(x, y) + src.channels(), out.pixel(x, y));
    const bool normalise = !plan.filmSpace && ordinary_ == OrdinaryInput::Normalise;
    auto scatter = [&](const StainField& field, const Layout& layout) {
        return compositeLayers(ctx, field, src, tile, groupSources(field, tile), layout);
    };
    if (!plan.perColour) {
        const Layout layout = layoutOf(plan.scattered, normalise, fields[0]);
        return resolve(ctx, scatter(fields[0], layout), layout);
    }
    // R and B passes scatter their channel (and on film space the film.L that normalises it); the
    // G pass everything else.
    Layout layouts[3];
    std::vector<float> sums[3];
    for (size_t c = 0; c < 3; ++c) {
        std::vector<int> channels;
        for (int k : plan.scattered)
            if (c == 1 ? k != plan.rgb[0] && k != plan.rgb[2] : k == plan.rgb[c] || k == plan.luminance)
                channels.push_back(k);
        layouts[c] = layoutOf(std::move(channels), normalise, fields[c]);
        sums[c] = scatter(fields[c], layouts[c]);
    }
    if (plan.filmSpace) return resolveFilmColours(ctx, plan, sums, layouts);
    for (size_t c = 0; c < 3; ++c) resolve(ctx, sums[c], layouts[c]);
}

}  // namespace filmcomp::nodes
