#pragma once
// The one scatter core every exposure-space op (Defocus, MotionBlur, Flare) is built on. A source
// pixel spreads its value through a *stain* (row spans with weights) into the output tile's exact
// accumulator; the ops differ only in the stain each source pixel gets. The core owns everything
// else: which channels are scattered, film-space vs ordinary images, binary vs energy stains,
// normalisation, passing tiles through when no stain does anything, and the exact/reference
// accumulation paths.
#include <filmcomp/node.h>

#include "nodes/kernels/stain.h"
#include "nodes/kernels/stain_outline.h"

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace filmcomp::nodes {

// The stain of every source pixel of a region (row-major), and storage for stains an op makes
// just for this tile (e.g. one motion path per distinct vector).
//
// An op may scatter a source at reduced resolution (the paper's "multi-resolution techniques"
// for large defocus): with scaleShift k > 0 its stain is given in pixels of a 2^k-times coarser
// grid, the source lands in the coarse cell (x >> k, y >> k), and the coarse sums are upsampled
// bilinearly and added. Coarse cells are global, so results stay independent of tiling.
//
// Occlusion: an op may also sort sources into depth layers (0 = farthest). Each layer is
// scattered on its own and the layers are composited front to back, each one's opacity being
// the light coverage it lays on a pixel (sum of 1 / stain area, capped at 1). So an opaque
// in-focus object hides the blur of what is behind it, and the blurred edge of a near object is
// partly transparent, as through a real lens. Within a layer, light mixes as in the paper.
//
// Blending: a source may also send a fraction of its light through a second stain (a diameter
// between two stain levels, see StainBank::blendFor): perPixel gets 1 - fraction, `next` the
// fraction, both scattered at the source's scale shift, each with its own energy share and light
// coverage. So the image moves continuously with the diameter.
struct StainField {
    static constexpr int kMaxScaleShift = 2;
    static constexpr int kResolutions = kMaxScaleShift + 1;  // scale shifts 0..kMaxScaleShift

    struct Blend {
        const kernels::Stain* next = nullptr;  // null: perPixel alone
        float fraction = 0;                    // of the light through `next`, in (0, 1)
    };

    Box2i region;
    std::vector<const kernels::Stain*> perPixel;
    std::vector<Blend> blend;  // per source pixel; empty = none blended
    std::vector<uint8_t> scaleShift;  // per source pixel; empty = all full resolution
    int layers = 1;                   // > 1: `layer` holds each source pixel's depth layer
    std::vector<uint8_t> layer;
    // quality: fast: the outline a source's stain is scattered through instead of its spans
    // (stain_outline.h), null for its spans; empty = spans for all. perPixel still gives the
    // stain's reach (widened to cover the outline, StainBank::widenReach) and weight sum.
    std::vector<const kernels::StainOutline*> outline;
    std::deque<kernels::Stain> owned;
    // The colour pass the stains are for (ScatterPlan::perColour): 0 R, 1 G, 2 B; -1 = one pass
    // for every channel.
    int colour = -1;

    const kernels::Stain& keep(kernels::Stain s) { return owned.emplace_back(std::move(s)); }
    // Sends `fraction` of source i's light through `next` (allocating `blend` on first use).
    void blendInto(size_t i, const kernels::Stain& next, float fraction) {
        if (blend.empty()) blend.resize(perPixel.size());
        blend[i] = {&next, fraction};
    }
};

// How far the stains of each 32 x 32 cell of the frame reach (GafferImage's DiskBlur tile
// bound), from the op's analysis in prepare(). A tile then reads, stains and scatters only the
// sources of cells that can reach it; one that no neighbour reaches and whose own stains are the
// pixels themselves (in focus, nothing emitting) is its input, and pulls nothing else.
class ReachGrid {
public:
    static constexpr int kCell = 32;

    ReachGrid() = default;  // empty: every source may reach as far as the op's largest stain
    explicit ReachGrid(const Box2i& window);
    bool empty() const { return cells_.empty(); }  // until resolve()

    // Records a source pixel's measure (its stain diameter, speed, brightness): cells keep the
    // largest; NaN records nothing. `finite`: the pixel's scattered values are known finite. A
    // cell is identity only if all of its are, since non-finite values are replaced (and
    // counted) by compute(), and a tile claimed identity would keep them.
    void add(int x, int y, double measure, bool finite);
    // Each cell's reach and whether all its stains are the pixel itself, from its largest
    // measure; `describe` must not decrease the reach for a larger measure.
    struct CellStains {
        int reach = 0;
        bool identity = true;
    };
    void resolve(const std::function<CellStains(double largestMeasure)>& describe);

    // The box of the sources whose stains can reach `tile`: the tile itself at least.
    Box2i sourcesReaching(const Box2i& tile, int maxReach) const;
    // Whether every source reaching `tile` leaves its pixel as it is.
    bool identityOver(const Box2i& tile, int maxReach) const;

private:
    template <class Fn>
    void forEachCell(const Box2i& box, Fn fn) const;  // cells overlapping `box`: fn(index, cellBox)

    Box2i window_;
    int columns_ = 0;
    std::vector<double> measure_;  // per cell, -inf = no source
    std::vector<uint8_t> finite_;  // per cell: every value recorded was known finite
    std::vector<CellStains> cells_;
};

// What every scatter op settles per render; ops derive their own plans from it.
struct ScatterPlan : Plan {
    std::vector<int> scattered;  // input channels scattered (the others pass through, like Z)
    bool filmSpace = false;
    int reach = 0;  // the largest |dx|, |dy| any stain of this render reaches; 0 = nothing to do
    ReachGrid cells;  // per-cell reach, when the op measured its sources; else `reach` everywhere
    // Per-colour scatter (set by scatterPerColour()): R, G and B each go through their own stains
    // (chromatic aberration, colour apertures), in three passes; see compute().
    bool perColour = false;
    std::array<int, 3> rgb{-1, -1, -1};  // input channels R, G, B when perColour
    int luminance = -1;                  // film space: the input's film.L channel when perColour
};

// What a scattered image is on ordinary (not film-space) input.
enum class OrdinaryInput {
    Normalise,  // divided by the coverage weight that arrived: a blur (flat stays flat)
    Add,        // added light: out = sum of stains (Flare)
};

class ScatterOp : public Node {
public:
    // Reads the parameters of scatterParamSpecs().
    ScatterOp(const NodeParams& params, OrdinaryInput ordinary);

    Box2i inputRegion(size_t slot, const Box2i& tile, const Plan& plan) const override;
    int identityInput(const Box2i& tile, const Plan& plan) const override;
    void compute(TileContext& ctx, const Plan& plan) const final;

    // Common parameters, to append to an op's NodeType parameter list: `quality: exact |
    // reference`, and `stain: binary | energy` for ops that move light rather than add it
    // (OrdinaryInput::Normalise). `moreQualities` are further values of `quality`, which the op
    // interprets in stains().
    static std::vector<ParamSpec> scatterParamSpecs(OrdinaryInput ordinary,
                                                    const std::string& qualityDoc =
                                                        "exact: span scatter; reference: brute-force splat (test oracle)",
                                                    const std::vector<std::string>& moreQualities = {});

protected:
    const std::string& quality() const { return quality_; }

    // Whole-frame analysis in prepare(): visits every pixel (all channels) of an input's data
    // window, a band of rows at a time, so no second full frame is held.
    static void scanInput(PrepareContext& ctx, size_t slot,
                          const std::function<void(int x, int y, const float* pixel)>& visit);

    // Whether a pixel of the input holds only finite values in the scattered channels.
    static bool scatteredFinite(const ScatterPlan& plan, const float* pixel);
    // Called by the op's prepare(): decides which channels are scattered (every channel of a
    // film-space image that ToFilmSpace weighted; on ordinary images every channel but
    // `keepChannels`, which pass through like Z).
    void resolveChannels(ScatterPlan& plan, const ImageInfo& input, const std::vector<std::string>& keepChannels) const;
    // After resolveChannels(): scatter R, G and B through their own stains, stains() being called
    // once per colour (StainField::colour). Fails unless R, G and B (and on film space film.L) are
    // scattered; `why` names what asks for it, for that error.
    void scatterPerColour(ScatterPlan& plan, const ImageInfo& input, const std::string& why) const;
    // Fills field.perPixel for every source pixel of field.region (src holds their pixels), for
    // the colour pass field.colour. `plan` is the op's own, made by its prepare().
    virtual void stains(TileContext& ctx, const Plan& plan, const ImageBuffer& src, StainField& field) const = 0;

private:
    struct Layout;
    // Indices (into field.perPixel) of the sources that reach the tile, per (layer, scale shift).
    using SourceGroups = std::vector<std::vector<uint32_t>>;
    static SourceGroups groupSources(const StainField& field, const Box2i& tile);
    // Scatters `sources` (all of scale shift `shift`) into `box`, a box of that resolution's
    // grid; returns the sums, layout.accumulated floats per pixel.
    std::vector<float> accumulate(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                  const Box2i& box, int shift, const std::vector<uint32_t>& sources,
                                  const Layout& layout) const;
    // All resolutions of one layer, upsampled and added: sums over the tile.
    std::vector<float> accumulateLayer(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                       const Box2i& tile, const SourceGroups& groups, int layer,
                                       const Layout& layout) const;
    // The layers composited front to back: sums over the tile.
    std::vector<float> compositeLayers(const TileContext& ctx, const StainField& field, const ImageBuffer& src,
                                       const Box2i& tile, const SourceGroups& groups, const Layout& layout) const;
    static Layout layoutOf(std::vector<int> channels, bool normalise, const StainField& field);
    // The tile's scattered channels of `layout` from its sums (the others are set by the caller).
    static void resolve(TileContext& ctx, const std::vector<float>& sums, const Layout& layout);
    // Film space, per colour: each colour's channel over its own pass's film.L, times their mix.
    static void resolveFilmColours(TileContext& ctx, const ScatterPlan& plan, const std::vector<float> (&sums)[3],
                                   const Layout (&layouts)[3]);

    OrdinaryInput ordinary_;
    bool energy_ = false;
    std::string quality_;
    bool reference_ = false;
};

}  // namespace filmcomp::nodes
