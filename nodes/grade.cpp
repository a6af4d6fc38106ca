#include "nodes/grade.h"

#include "nodes/pointwise.h"

#include <cmath>

namespace filmcomp::nodes {

namespace {

class Grade final : public Node {
public:
    explicit Grade(const NodeParams& p)
        : Node(p.decl()),
          gain_(rgbaParam(p, "gain", 1.0)),
          offset_(rgbaParam(p, "offset", 0.0)),
          gamma_(rgbaParam(p, "gamma", 1.0)) {
        // Per channel and excluding 0, which a spec's range cannot say.
        for (double g : gamma_)
            if (!(g > 0)) p.fail("gamma", "must be positive");
    }
    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        if (!in[0]->rgb().valid()) fail("the input has no R, G, B channels to grade");
        return *in[0];
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        const ImageInfo& info = ctx.outputInfo();
        const ImageInfo::Rgb rgb = info.rgb();
        const int alpha = info.channelIndex("A");
        const int nch = int(info.channels.size());
        const int targets[4] = {rgb.r, rgb.g, rgb.b, alpha};
        computePointwise(ctx, [&](const float* in, float* out) {
            std::copy(in, in + nch, out);
            for (int k = 0; k < 4; ++k) {
                if (targets[k] < 0) continue;
                double v = double(in[targets[k]]) * gain_[size_t(k)] + offset_[size_t(k)];
                // Negative values keep the linear part only: a power of a negative has no colour meaning.
                if (gamma_[size_t(k)] != 1.0 && v > 0) v = std::pow(v, 1.0 / gamma_[size_t(k)]);
                out[targets[k]] = float(v);
            }
        });
    }

private:
    std::array<double, 4> gain_, offset_, gamma_;
};

}  // namespace

NodeType gradeNodeType() {
    return {"Grade",
            "Per-channel gain, offset and gamma: out = (in * gain + offset) ^ (1 / gamma).",
            {ParamSpec::input("in", "input image"),
             ParamSpec::any("gain", 1, "multiplier: one number or R, G, B(, A)"),
             ParamSpec::any("offset", 0, "added after gain"),
             ParamSpec::any("gamma", 1, "applied last, > 0; values <= 0 are kept linear")},
            [](const NodeParams& p) { return std::make_unique<Grade>(p); }};
}

}  // namespace filmcomp::nodes
