// Mask and mix for every image op (withMaskAndMix in node.h): the op runs unchanged inside a
// node that dissolves, pixel by pixel, between the input the op mixes from and the op's result.
// The op sees contexts that report its own output info and, where its result reaches less far
// than the mix's (a Crop, a Transform moving the image), only the part of the tile it defines.
#include <filmcomp/node.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>

namespace filmcomp {

namespace {

constexpr const char* kMask = "mask";
constexpr const char* kMaskChannel = "mask_channel";
constexpr const char* kInvertMask = "invert_mask";
constexpr const char* kMix = "mix";

std::vector<ParamSpec> maskAndMixSpecs(const std::string& fromSlot) {
    const std::string from = "`" + fromSlot + "`";
    return {ParamSpec::optionalInput(kMask, "a matte limiting the effect: where its channel is 0 the result is " + from +
                                                ", where 1 the op's (pixel for pixel; 0 outside its data window)"),
            ParamSpec::string(kMaskChannel, "A", "the mask's channel; values are clamped to 0..1, NaN counts as 0"),
            ParamSpec::boolean(kInvertMask, false, "use 1 - mask"),
            ParamSpec::number(kMix, 1, "dissolve from " + from + " (0) to the op's result (1), times the mask").range(0, 1)};
}

// lerp(from, effect, weight), exact at both ends: weight 1 gives the op's value bit for bit (a
// plain from + (effect - from) * 1 would round), weight 0 the input's, whatever the other holds.
inline float dissolve(float from, float effect, float weight) {
    if (weight >= 1.f) return effect;
    if (weight <= 0.f) return from;
    return from * (1.f - weight) + effect * weight;
}

// A mask value as a weight: clamped to 0..1 (a matte above 1 does not extrapolate the op), NaN
// as no coverage.
inline float coverage(float v, bool invert) {
    const float c = std::isnan(v) ? 0.f : std::clamp(v, 0.f, 1.f);
    return invert ? 1.f - c : c;
}

// What the wrapped op works out for a render: its own output info (the mix's data window may be
// larger), its plan, and where each output channel sits in the input mixed from.
struct MaskedPlan : Plan {
    ImageInfo opInfo;
    PlanPtr opPlan;
    std::vector<int> fromIndex;  // -1: the input lacks the channel, so it mixes from 0
    int maskIndex = -1;
};

// The render as the op sees it: everything the engine says, but the op's own output.
class OpPrepareContext final : public PrepareContext {
public:
    OpPrepareContext(PrepareContext& outer, const ImageInfo& opInfo) : outer_(outer), opInfo_(opInfo) {}
    bool hasInput(size_t slot) const override { return outer_.hasInput(slot); }
    const ImageInfo& inputInfo(size_t slot) const override { return outer_.inputInfo(slot); }
    const ImageInfo& outputInfo() const override { return opInfo_; }
    const RenderSettings& settings() const override { return outer_.settings(); }
    ImageBuffer input(size_t slot, const Box2i& region) override { return outer_.input(slot, region); }
    void note(const std::string& text) override { outer_.note(text); }
    void checkCancelled() const override { outer_.checkCancelled(); }

private:
    PrepareContext& outer_;
    const ImageInfo& opInfo_;
};

// One tile as the op sees it: the part of the mix's tile inside the op's data window, computed
// into a buffer of the op's own.
class OpTileContext final : public TileContext {
public:
    OpTileContext(TileContext& outer, const ImageInfo& opInfo, const Box2i& tile)
        : outer_(outer), opInfo_(opInfo), tile_(tile), output_(tile, int(opInfo.channels.size())) {}
    const Box2i& tile() const override { return tile_; }
    bool hasInput(size_t slot) const override { return outer_.hasInput(slot); }
    const ImageInfo& inputInfo(size_t slot) const override { return outer_.inputInfo(slot); }
    const ImageInfo& outputInfo() const override { return opInfo_; }
    ImageBuffer input(size_t slot, const Box2i& region) override { return outer_.input(slot, region); }
    const ImageBuffer& inputTile(size_t slot) override {
        if (tile_ == outer_.tile()) return outer_.inputTile(slot);
        return gathered_.emplace_back(outer_.input(slot, tile_));
    }
    ImageBuffer& output() override { return output_; }
    // The op's contract guarantees the input has the op's channels and data window.
    void forwardInput(size_t slot) override { output_ = outer_.input(slot, tile_); }
    void count(const std::string& event, long long n) override { outer_.count(event, n); }
    void checkCancelled() const override { outer_.checkCancelled(); }

private:
    TileContext& outer_;
    const ImageInfo& opInfo_;
    Box2i tile_;
    ImageBuffer output_;
    std::deque<ImageBuffer> gathered_;  // inputTile()'s, for a tile cut to the op's data window
};

class MaskedOp final : public Node {
public:
    MaskedOp(const NodeParams& p, std::unique_ptr<Node> op, size_t fromSlot)
        : Node(p.decl()),
          op_(std::move(op)),
          fromSlot_(fromSlot),
          maskSlot_(op_->inputSlots().size()),
          masked_(p.has(kMask)),
          maskChannel_(p.string(kMaskChannel)),
          // A missing channel is the mask's fault unless a channel was named.
          maskChannelAt_(p.where(p.has(kMaskChannel) ? kMaskChannel : kMask)),
          invert_(p.boolean(kInvertMask)),
          mix_(float(p.number(kMix))) {
        if (masked_) maskId_ = p.find(kMask)->asString();
    }

    std::vector<std::string> inputSlots() const override {
        std::vector<std::string> slots = op_->inputSlots();
        slots.push_back(kMask);
        return slots;
    }
    bool inputOptional(size_t slot) const override { return slot == maskSlot_ || op_->inputOptional(slot); }

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override {
        ImageInfo out = opInfo(inputs);
        const ImageInfo* from = inputs[fromSlot_];
        if (!from)
            fail("mask and mix dissolve from input '" + inputSlots()[fromSlot_] + "', which is not connected");
        // Where the op has no pixels the result is still the input's, weighted.
        out.dataWindow = unite(out.dataWindow, from->dataWindow);
        if (masked_ && !inputs[maskSlot_]->hasChannel(maskChannel_)) {
            std::string has;
            for (const std::string& c : inputs[maskSlot_]->channels) has += (has.empty() ? "" : ", ") + c;
            throw Error("mask '" + maskId_ + "' has no channel '" + maskChannel_ + "'; it has " + has, maskChannelAt_, id());
        }
        return out;
    }

    std::string renderIdentity(const RenderSettings& settings) const override { return op_->renderIdentity(settings); }
    std::vector<std::string> filesRead() const override { return op_->filesRead(); }
    std::vector<std::string> filesWritten() const override { return op_->filesWritten(); }

    PlanPtr prepare(PrepareContext& ctx) const override {
        auto plan = std::make_shared<MaskedPlan>();
        std::vector<const ImageInfo*> inputs;
        for (size_t slot = 0; slot < maskSlot_; ++slot) inputs.push_back(ctx.hasInput(slot) ? &ctx.inputInfo(slot) : nullptr);
        plan->opInfo = op_->info(inputs);
        OpPrepareContext opCtx(ctx, plan->opInfo);
        plan->opPlan = op_->prepare(opCtx);
        if (!plan->opPlan) plan->opPlan = std::make_shared<const Plan>();
        const ImageInfo& from = ctx.inputInfo(fromSlot_);
        for (const std::string& c : ctx.outputInfo().channels) plan->fromIndex.push_back(from.channelIndex(c));
        if (masked_) plan->maskIndex = ctx.inputInfo(maskSlot_).channelIndex(maskChannel_);
        return plan;
    }

    Box2i inputRegion(size_t slot, const Box2i& tile, const Plan& plan) const override {
        if (slot == maskSlot_) return tile;
        const MaskedPlan& p = planAs<MaskedPlan>(plan);
        const Box2i opTile = intersect(tile, p.opInfo.dataWindow);
        Box2i need = opTile.empty() ? Box2i{} : op_->inputRegion(slot, opTile, *p.opPlan);
        if (slot == fromSlot_) need = unite(need, tile);
        return need;
    }

    // A tile the op leaves as its input stays so whatever the mix.
    int identityInput(const Box2i& tile, const Plan& plan) const override {
        const MaskedPlan& p = planAs<MaskedPlan>(plan);
        if (!p.opInfo.dataWindow.contains(tile)) return -1;
        const int same = op_->identityInput(tile, *p.opPlan);
        return same == int(fromSlot_) ? same : -1;
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        const MaskedPlan& p = planAs<MaskedPlan>(plan);
        const Box2i& tile = ctx.tile();
        const Box2i opTile = intersect(tile, p.opInfo.dataWindow);
        OpTileContext opCtx(ctx, p.opInfo, opTile);
        if (!opTile.empty()) op_->compute(opCtx, *p.opPlan);
        const ImageBuffer& effect = opCtx.output();
        const ImageBuffer from = ctx.input(fromSlot_, tile);
        std::optional<ImageBuffer> mask;
        if (masked_) mask = ctx.input(maskSlot_, tile);
        ImageBuffer& out = ctx.output();
        const size_t nch = p.fromIndex.size();
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const float weight = mix_ * (mask ? coverage(mask->pixel(x, y)[p.maskIndex], invert_) : 1.f);
                const float* f = from.pixel(x, y);
                const float* e = opTile.contains(x, y) ? effect.pixel(x, y) : nullptr;
                float* o = out.pixel(x, y);
                for (size_t c = 0; c < nch; ++c)
                    o[c] = dissolve(p.fromIndex[c] >= 0 ? f[p.fromIndex[c]] : 0.f, e ? e[c] : 0.f, weight);
            }
    }

private:
    ImageInfo opInfo(const std::vector<const ImageInfo*>& inputs) const {
        return op_->info(std::vector<const ImageInfo*>(inputs.begin(), inputs.begin() + std::ptrdiff_t(maskSlot_)));
    }

    std::unique_ptr<Node> op_;
    size_t fromSlot_, maskSlot_;
    bool masked_;
    std::string maskId_, maskChannel_;
    SourceLocation maskChannelAt_;
    bool invert_;
    float mix_;
};

}  // namespace

NodeType withMaskAndMix(NodeType type, std::string fromSlot) {
    std::vector<ParamSpec> added = maskAndMixSpecs(fromSlot);
    for (const ParamSpec& spec : added)
        for (const ParamSpec& own : type.params)
            if (own.name == spec.name)
                throw std::logic_error(type.name + " declares '" + spec.name + "' itself, which withMaskAndMix adds");
    // The op reads its declaration against its own parameters only.
    auto opParams = std::make_shared<const std::vector<ParamSpec>>(type.params);
    type.params.insert(type.params.end(), added.begin(), added.end());
    type.create = [makeOp = std::move(type.create), opParams, fromSlot](const NodeParams& p) -> std::unique_ptr<Node> {
        std::unique_ptr<Node> op = makeOp(NodeParams(p.decl(), *opParams));
        const std::vector<std::string> slots = op->inputSlots();
        const auto from = std::find(slots.begin(), slots.end(), fromSlot);
        if (from == slots.end())
            throw std::logic_error(p.decl().type + " has no input '" + fromSlot + "' to mix from");
        if (!p.has(kMask)) {
            // Said, then ignored, is a mistake the artist would not see.
            for (const char* needsMask : {kMaskChannel, kInvertMask})
                if (p.has(needsMask)) p.fail(needsMask, "is given without a mask");
            if (p.number(kMix) == 1) return op;
        }
        return std::make_unique<MaskedOp>(p, std::move(op), size_t(from - slots.begin()));
    };
    return type;
}

}  // namespace filmcomp
