#include "nodes/from_film_space.h"

#include "nodes/film_space.h"
#include "nodes/kernels/film_curve.h"

#include <cfloat>
#include <cmath>

namespace filmcomp::nodes {

namespace {

class FromFilmSpace final : public Node {
public:
    using Node::Node;

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        const ImageInfo& src = *in[0];
        if (!isFilmSpace(src) || !src.hasChannel(kFilmLuminance))
            fail("the input is not in film space (no film.L channel): put a ToFilmSpace upstream");
        curve_ = kernels::FilmCurve::parse(src.metadata.at(kFilmCurveKey));
        ImageInfo out = src;
        out.channels.erase(out.channels.begin() + src.channelIndex(kFilmLuminance));
        out.metadata.erase(kFilmCurveKey);
        out.metadata.erase(kFilmChannelsKey);
        return out;
    }

    void compute(TileContext& ctx) const override {
        const ImageInfo& in = ctx.inputInfo(0);
        const int lum = in.channelIndex(kFilmLuminance);
        const int nin = int(in.channels.size());
        // Per input channel: -1 dropped (film.L), 0 passed through, 1 colour (F^-1), 2 alpha.
        std::vector<int> role(size_t(nin), 0);
        for (const std::string& name : filmWeightedChannels(in)) role[size_t(in.channelIndex(name))] = name == "A" ? 2 : 1;
        role[size_t(lum)] = -1;
        const ImageBuffer src = ctx.input(0, ctx.tile());
        ImageBuffer& out = ctx.output();
        for (size_t i = 0; i < out.pixelCount(); ++i) {
            const float* s = src.data() + i * size_t(nin);
            float* d = out.data() + i * size_t(nin - 1);
            const double weight = s[lum];
            // Nothing but black (or no light at all) arrived: black, never 0/0. Below the smallest
            // normal float the ratio would be mostly rounding noise.
            const bool lit = weight >= double(FLT_MIN);
            int o = 0;
            for (int c = 0; c < nin; ++c) {
                if (role[size_t(c)] < 0) continue;
                double v = s[c];
                if (role[size_t(c)] > 0) {
                    const double ratio = lit ? v / weight : 0.0;
                    v = role[size_t(c)] == 1 ? curve_.invert(ratio) : ratio;
                    if (!std::isfinite(v)) v = 0;
                }
                d[o++] = float(v);
            }
        }
    }

private:
    // Read from the input's metadata in info(), which the engine calls before any tile.
    mutable kernels::FilmCurve curve_ = kernels::FilmCurve::gamma(1.0);
};

}  // namespace

NodeType fromFilmSpaceNodeType() {
    return {"FromFilmSpace",
            "Back from film space: colour = F^-1(value / film.L), A = A / film.L, film.L dropped; "
            "black where film.L is below the smallest normal float (nothing but black arrived).",
            {ParamSpec::input("in", "a film-space image (ToFilmSpace, then exposure-space ops)")},
            [](const NodeParams& p) { return std::make_unique<FromFilmSpace>(p.decl()); }};
}

}  // namespace filmcomp::nodes
