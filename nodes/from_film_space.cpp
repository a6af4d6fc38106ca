#include "nodes/from_film_space.h"

#include "nodes/film_space.h"
#include "nodes/kernels/film_curve.h"

#include <cfloat>
#include <cmath>
#include <vector>

namespace filmcomp::nodes {

namespace {

class FromFilmSpace final : public Node {
public:
    using Node::Node;

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        const ImageInfo& src = *in[0];
        if (!isFilmSpace(src) || !src.hasChannel(kFilmLuminance))
            fail("the input is not in film space (no film.L channel): put a ToFilmSpace upstream");
        kernels::FilmCurve::parse(src.metadata.at(kFilmCurveKey));  // refused here, not at the first tile
        ImageInfo out = src;
        out.channels.erase(out.channels.begin() + src.channelIndex(kFilmLuminance));
        out.metadata.erase(kFilmCurveKey);
        out.metadata.erase(kFilmChannelsKey);
        return out;
    }

    // The curve the film-space image carries, and what to do with each input channel.
    struct Roles : Plan {
        kernels::FilmCurve curve = kernels::FilmCurve::gamma(1.0);
        int luminance = -1;
        std::vector<int> role;  // per input channel: -1 dropped (film.L), 0 passed through, 1 colour (F^-1), 2 alpha
        std::vector<int> colours;  // the channels of role 1, which F^-1 applies to
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        const ImageInfo& in = ctx.inputInfo(0);
        auto plan = std::make_shared<Roles>();
        plan->curve = kernels::FilmCurve::parse(in.metadata.at(kFilmCurveKey));
        plan->luminance = in.channelIndex(kFilmLuminance);
        plan->role.assign(in.channels.size(), 0);
        for (const std::string& name : filmWeightedChannels(in))
            plan->role[size_t(in.channelIndex(name))] = name == "A" ? 2 : 1;
        plan->role[size_t(plan->luminance)] = -1;
        for (size_t c = 0; c < plan->role.size(); ++c)
            if (plan->role[c] == 1) plan->colours.push_back(int(c));
        return plan;
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        const Roles& roles = planAs<Roles>(plan);
        const std::vector<int>& role = roles.role;
        const int lum = roles.luminance;
        const int nin = int(role.size());
        const ImageBuffer& src = ctx.inputTile(0);
        ImageBuffer& out = ctx.output();
        const size_t pixels = out.pixelCount();
        const std::vector<int>& colours = roles.colours;
        // Every colour's value / film.L of the tile first, then F^-1 of them all in one call (a
        // gamma curve's is vectorised), then the pixels.
        // Per thread, kept across tiles: a fresh 0.4 MB a tile was page faults, not arithmetic.
        // Taken only after the input is gathered: a thread waiting for its inputs may compute
        // another tile of this node meanwhile, but nothing from here on waits.
        thread_local std::vector<double> curved;
        curved.resize(std::max(curved.size(), pixels * colours.size()));
        auto ratio = [&](const float* s, int c) {
            const double weight = s[lum];
            // Nothing but black (or no light at all) arrived: black, never 0/0. Below the smallest
            // normal float the ratio would be mostly rounding noise.
            return weight >= double(FLT_MIN) ? double(s[c]) / weight : 0.0;
        };
        for (size_t i = 0; i < pixels; ++i)
            for (size_t k = 0; k < colours.size(); ++k)
                curved[i * colours.size() + k] = ratio(src.data() + i * size_t(nin), colours[k]);
        roles.curve.invertMany(curved.data(), curved.data(), pixels * colours.size());
        for (size_t i = 0; i < pixels; ++i) {
            const float* s = src.data() + i * size_t(nin);
            float* d = out.data() + i * size_t(nin - 1);
            const double* f = curved.data() + i * colours.size();
            int o = 0;
            for (int c = 0; c < nin; ++c) {
                if (role[size_t(c)] < 0) continue;
                double v = s[c];
                if (role[size_t(c)] > 0) {
                    v = role[size_t(c)] == 1 ? *f++ : ratio(s, c);
                    if (!std::isfinite(v)) v = 0;
                }
                d[o++] = float(v);
            }
        }
    }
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
