#pragma once
// The one scatter core every exposure-space op (Defocus, MotionBlur, Flare) is built on. A source
// pixel spreads its value through a *stain* (row spans with weights) into the output tile's exact
// accumulator; the ops differ only in the stain each source pixel gets. The core owns everything
// else: which channels are scattered, film-space vs ordinary images, binary vs energy stains,
// normalisation, passing tiles through when no stain does anything, and the exact/reference
// accumulation paths.
#include <filmcomp/node.h>

#include "nodes/kernels/stain.h"

#include <deque>
#include <string>
#include <vector>

namespace filmcomp::nodes {

// The stain of every source pixel of a region (row-major), and storage for stains an op makes
// just for this tile (e.g. one motion path per distinct vector).
struct StainField {
    Box2i region;
    std::vector<const kernels::Stain*> perPixel;
    std::deque<kernels::Stain> owned;

    const kernels::Stain& keep(kernels::Stain s) { return owned.emplace_back(std::move(s)); }
};

bool isIdentity(const kernels::Stain& s);  // just the source pixel with weight 1
const kernels::Stain& identityStain();

// What a scattered image is on ordinary (not film-space) input.
enum class OrdinaryInput {
    Normalise,  // divided by the coverage weight that arrived: a blur (flat stays flat)
    Add,        // added light: out = sum of stains (Flare)
};

class ScatterOp : public Node {
public:
    explicit ScatterOp(const NodeDecl& decl, OrdinaryInput ordinary);

    Box2i inputRegion(size_t slot, const Box2i& tile) const override;
    void compute(TileContext& ctx) const final;

    // Common parameters, to append to an op's NodeType parameter list: `quality: exact |
    // reference`, and `stain: binary | energy` for ops that move light rather than add it.
    static std::vector<ParamSpec> scatterParamSpecs(bool withStainMode = true);

protected:
    // Called by the op's prepare(): decides which channels are scattered (every channel of a
    // film-space image that ToFilmSpace weighted; on ordinary images every channel but
    // `keepChannels`, which pass through like Z).
    void resolveChannels(const ImageInfo& input, const std::vector<std::string>& keepChannels);
    // The largest |dx|, |dy| any stain of this render reaches; 0 = nothing to do at all.
    virtual int maxReach() const = 0;
    // Fills field.perPixel for every source pixel of field.region (src holds their pixels).
    virtual void stains(TileContext& ctx, const ImageBuffer& src, StainField& field) const = 0;

private:
    OrdinaryInput ordinary_;
    bool energy_ = false;
    bool reference_ = false;
    // Per render, from resolveChannels().
    std::vector<int> scattered_;
    bool filmSpace_ = false;
};

}  // namespace filmcomp::nodes
