#include "nodes/flare.h"

#include "nodes/film_space.h"
#include "nodes/kernels/segment.h"
#include "nodes/scatter_op.h"

#include <cmath>
#include <sstream>

namespace filmcomp::nodes {

namespace {

class Flare final : public ScatterOp {
public:
    explicit Flare(const NodeParams& p)
        : ScatterOp(p, OrdinaryInput::Add),
          threshold_(p.number("threshold")),
          length_(p.number("length")),
          angle_(p.number("angle")),
          falloff_(p.number("falloff")),
          gain_(p.number("gain")),
          streaks_(p.integer("streaks")) {
        for (const auto& [key, v] : p.value("glow").asMap())
            if (key != "size" && key != "gain") p.fail("glow", "unknown key '" + key + "' (size, gain)");
        glowSize_ = p.mapKey("glow", "size")->asFiniteNumber();
        glowGain_ = p.mapKey("glow", "gain")->asFiniteNumber();
        if (glowSize_ < 0 || glowSize_ > kernels::kMaxStainDiameter) p.fail("glow", "size must be from 0 to 2048 px");
        if (glowGain_ < 0) p.fail("glow", "gain must not be negative");
        stain_ = buildStain();
    }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        if (!isFilmSpace(*in[0]) && !in[0]->rgb().valid()) fail("the input has no R, G, B channels to measure brightness");
        return *in[0];
    }

    PlanPtr prepare(PrepareContext& ctx) const override {
        const ImageInfo& info = ctx.inputInfo(0);
        auto plan = std::make_shared<FlarePlan>();
        resolveChannels(*plan, info, {"Z"});
        plan->luminance = Luminance::of(info);
        // Simulate only what is called for: find out once whether anything emits at all, and where.
        long long emitters = 0;
        plan->cells = ReachGrid(info.dataWindow);
        scanInput(ctx, 0, [&](int x, int y, const float* px) {
            emitters += emits(*plan, px);
            plan->cells.add(x, y, plan->luminance.of(px), scatteredFinite(*plan, px));
        });
        std::ostringstream threshold;
        threshold << threshold_;
        if (emitters == 0) {
            ctx.note("nothing above threshold " + threshold.str() + ", skipped");
            return plan;
        }
        plan->reach = stain_.reach;
        // A cell whose brightest pixel does not emit holds only identity stains.
        plan->cells.resolve([&](double brightest) {
            return brightest > threshold_ ? ReachGrid::CellStains{stain_.reach, false} : ReachGrid::CellStains{};
        });
        ctx.note(std::to_string(emitters) + " pixels above threshold " + threshold.str() + " emit flare");
        return plan;
    }

    void stains(TileContext&, const Plan& opPlan, const ImageBuffer& src, StainField& field) const override {
        const FlarePlan& plan = planAs<FlarePlan>(opPlan);
        for (size_t i = 0; i < field.perPixel.size(); ++i)
            if (emits(plan, src.data() + i * size_t(src.channels()))) field.perPixel[i] = &stain_;
    }

private:
    // Brightness that decides emission: film.L in film space, else the paper's digital luminance.
    struct Luminance {
        int film = -1, r = -1, g = -1, b = -1;
        static Luminance of(const ImageInfo& info) {
            Luminance l;
            if (isFilmSpace(info)) l.film = info.channelIndex(kFilmLuminance);
            else {
                const ImageInfo::Rgb rgb = info.rgb();
                l.r = rgb.r, l.g = rgb.g, l.b = rgb.b;
            }
            return l;
        }
        double of(const float* px) const {
            return film >= 0 ? px[film]
                             : kPaperLuminance[0] * px[r] + kPaperLuminance[1] * px[g] + kPaperLuminance[2] * px[b];
        }
    };

    // This render's measure of brightness (its reach is 0 when nothing emits).
    struct FlarePlan : ScatterPlan {
        Luminance luminance;
    };

    bool emits(const FlarePlan& plan, const float* px) const { return plan.luminance.of(px) > threshold_; }

    // The emitter's stain: itself (weight 1), `streaks` rays and the glow disc, all added.
    kernels::Stain buildStain() const {
        std::vector<kernels::Span> spans{{0, 0, 1, 1.0f}};
        for (int k = 0; k < streaks_ && length_ >= 1; ++k) {
            const kernels::Direction d = kernels::screenDirection(angle_ + 360.0 * k / streaks_);
            const double dx = d.dx, dy = d.dy;
            // Start half a pixel out along the major axis, so the ray never covers the emitter itself.
            const double start = 0.5 / std::max(std::fabs(dx), std::fabs(dy));
            const kernels::Stain ray = kernels::segmentStain(
                dx * start, dy * start, dx * length_, dy * length_, [&](double t) {
                    const double r = start + t * (length_ - start);
                    return float(gain_ * std::pow(1 - r / length_, falloff_));
                });
            spans.insert(spans.end(), ray.spans.begin(), ray.spans.end());
        }
        const double radius = glowSize_ / 2;
        const int extent = int(std::ceil(radius));
        for (int y = -extent; y <= extent; ++y)
            for (int x = -extent; x <= extent; ++x) {
                const double r = std::hypot(double(x), double(y));
                if ((x == 0 && y == 0) || r >= radius) continue;
                const double w = glowGain_ * (1 - r / radius) * (1 - r / radius);
                if (w > 0) spans.push_back({y, x, x + 1, float(w)});
            }
        return kernels::stainFromSpans(std::move(spans));
    }

    double threshold_, length_, angle_, falloff_, gain_;
    int streaks_;
    double glowSize_, glowGain_;
    kernels::Stain stain_;
};

}  // namespace

NodeType flareNodeType() {
    std::vector<ParamSpec> params{
        ParamSpec::input("in", "image (film space or ordinary)"),
        ParamSpec::number("threshold", 1, "luminance (film.L in film space) above which a pixel emits"),
        ParamSpec::integer("streaks", 4, "number of star rays (0 = none)").range(0, 64),
        ParamSpec::number("length", 60, "ray length").range(0, kernels::kMaxStainDiameter / 2, "px"),
        ParamSpec::number("angle", 0, "direction of the first ray, degrees counter-clockwise from +x on screen"),
        ParamSpec::number("falloff", 2, "ray weight = gain * (1 - r / length) ^ falloff").atLeast(0),
        ParamSpec::number("gain", 0.25, "ray weight at the emitter").atLeast(0),
        ParamSpec::map("glow", Value::map({{"size", 0}, {"gain", 0.1}}),
                       "{size: diameter px, gain: g}: a soft halo, weight g * (1 - r / radius)^2 (size 0 = none); a "
                       "key left out keeps its default")};
    for (ParamSpec& spec : ScatterOp::scatterParamSpecs(OrdinaryInput::Add)) params.push_back(std::move(spec));
    return {"Flare",
            "Pixels above the threshold add star rays and a glow to every channel (film.L too, so on black a ray "
            "shows the source's colour); pixels below emit nothing, and tiles no emitter reaches pass through.",
            std::move(params), [](const NodeParams& p) { return std::make_unique<Flare>(p); }};
}

}  // namespace filmcomp::nodes
