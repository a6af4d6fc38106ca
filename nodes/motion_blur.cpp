#include "nodes/motion_blur.h"

#include "nodes/kernels/segment.h"
#include "nodes/motion_path.h"
#include "nodes/scatter_op.h"

#include <cmath>
#include <optional>
#include <unordered_map>

namespace filmcomp::nodes {

namespace {

class MotionBlur final : public ScatterOp {
public:
    explicit MotionBlur(const NodeParams& p) : ScatterOp(p, OrdinaryInput::Normalise) {
        const bool constant = p.has("length") || p.has("angle");
        if (constant && p.has("vectors")) p.fail("vectors", "give either length/angle or vectors, not both");
        if (!constant && !p.has("vectors")) fail("needs length and angle (constant motion) or vectors (per pixel)");
        if (constant) {
            if (!p.has("length")) p.fail("angle", "needs length, the streak to point that way");
            const double length = p.number("length");
            const kernels::Direction d = kernels::screenDirection(p.number("angle"));
            constantStreak_ = {length * d.dx, length * d.dy};
        }
        vectorChannels_ = readVectorChannels(p);
        if (const Value* camera = p.find("camera")) {
            if (!camera->isString() || camera->asString() != "scene")
                p.fail("camera", "MotionBlur takes 'camera: scene' (the shutter of settings.camera)");
            if (p.has("shutter")) p.fail("shutter", "give shutter or camera: scene, not both");
            shutterFromScene_ = true;
        } else {
            shutter_ = p.at("shutter", [&] { return readShutter(p.value("shutter")); });
        }
    }

    std::vector<std::string> inputSlots() const override { return {"in", "vectors"}; }
    bool inputOptional(size_t slot) const override { return slot == 1; }
    std::string renderIdentity(const RenderSettings& settings) const override {
        return shutterFromScene_ ? settings.camera.canonical() : "";
    }
    ImageInfo info(const std::vector<const ImageInfo*>& in) const override { return *in[0]; }

    // This render's shutter (the node's, or settings.camera's) and the paths it gives.
    struct MotionPlan : ScatterPlan {
        Shutter shutter;
        kernels::Stain streak;  // constant motion's one path
        int u = -1, v = -1;     // the vector channels
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        auto plan = std::make_shared<MotionPlan>();
        MotionPlan& p = *plan;
        p.shutter = shutter_;
        if (shutterFromScene_) {
            const Value* s = ctx.settings().camera.find("shutter");
            if (!s) fail("camera: scene, but settings.camera has no shutter");
            p.shutter = readShutter(*s);
        }
        resolveChannels(p, ctx.inputInfo(0), {"Z"});
        if (p.shutter.duration() == 0) {
            ctx.note("shutter closed (open == close): nothing moves, skipped");
            return plan;
        }
        if (constantStreak_) {
            p.streak = pathStain(p, constantStreak_->first / p.shutter.duration(),
                                 constantStreak_->second / p.shutter.duration());
            p.reach = p.streak.reach;
        } else {
            const ImageInfo& info = ctx.inputInfo(1);
            const std::string missing = findVectorChannels(info, vectorChannels_, p.u, p.v);
            if (!missing.empty()) fail(missing);
            // The reach is the longest path of this frame, and of each cell.
            double longest = 0;
            p.cells = ReachGrid(ctx.inputInfo(0).dataWindow);
            scanInput(ctx, 1, [&](int x, int y, const float* px) {
                const double speed = std::hypot(double(px[p.u]), double(px[p.v]));
                // The image's own values are not seen here (this scans the vectors).
                p.cells.add(x, y, std::isfinite(speed) ? speed : 0.0, false);
                if (std::isfinite(speed)) longest = std::max(longest, speed);  // broken vectors: no motion
            });
            p.reach = pathReach(p.shutter, longest);
            p.cells.resolve([&](double fastest) {
                const int reach = pathReach(p.shutter, fastest);
                return ReachGrid::CellStains{reach, reach == 0};
            });
        }
        if (p.reach == 0) ctx.note("every path is shorter than a pixel: nothing moves, skipped");
        return plan;
    }

    void stains(TileContext& ctx, const Plan& opPlan, const ImageBuffer&, StainField& field) const override {
        const MotionPlan& p = planAs<MotionPlan>(opPlan);
        if (constantStreak_) {
            std::fill(field.perPixel.begin(), field.perPixel.end(), &p.streak);
            return;
        }
        const ImageBuffer vectors = ctx.input(1, field.region);
        // Pixels moving alike share one rasterised path: keyed by the exact bits of (u, v).
        std::unordered_map<uint64_t, const kernels::Stain*> paths;
        size_t i = 0;
        for (int y = field.region.y0; y < field.region.y1; ++y)
            for (int x = field.region.x0; x < field.region.x1; ++x, ++i) {
                const PixelMotion m = pixelMotion(vectors.pixel(x, y), p.u, p.v);
                const kernels::Stain*& path = paths[m.key];
                if (!path) path = &field.keep(pathStain(p, m.u, -double(m.v)));  // +v is up on screen
                field.perPixel[i] = path;
            }
    }

private:
    // Paths longer than the plan's reach (when it has one) are shortened to it.
    static kernels::Stain pathStain(const MotionPlan& p, double dx, double dy) {
        return nodes::pathStain(p.shutter, dx, dy, p.reach > 0 ? double(p.reach) : kernels::kMaxStainDiameter);
    }

    std::optional<std::pair<double, double>> constantStreak_;  // (dx, dy) over the whole shutter
    std::vector<std::string> vectorChannels_;
    bool shutterFromScene_ = false;
    Shutter shutter_;
};

}  // namespace

NodeType motionBlurNodeType() {
    std::vector<ParamSpec> params{
        ParamSpec::input("in", "image to blur"),
        ParamSpec::number("length", {}, "constant motion: streak length over the whole shutter interval")
            .range(0, kernels::kMaxStainDiameter, "px"),
        ParamSpec::number("angle", 0, "constant motion: direction, degrees counter-clockwise from +x on screen"),
        ParamSpec::optionalInput("vectors", "per-pixel motion: node with u, v in px per frame (+v up on screen)"),
        vectorChannelsSpec(),
        shutterSpec(),
        ParamSpec::string("camera", {}, "'scene': take the shutter from settings.camera.shutter")};
    for (ParamSpec& spec : ScatterOp::scatterParamSpecs(OrdinaryInput::Normalise)) params.push_back(std::move(spec));
    return {"MotionBlur",
            "Scatters each pixel along the exact rasterised path it travels while the shutter is open "
            "(pixels with centres on the segment, half-open along its major axis). Paths under a pixel leave it untouched.",
            std::move(params), [](const NodeParams& p) { return std::make_unique<MotionBlur>(p); }};
}

}  // namespace filmcomp::nodes
