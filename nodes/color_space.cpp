#include "nodes/color_space.h"

#include "nodes/color_op.h"

#include <memory>

namespace filmcomp::nodes {
namespace {

class ColorSpaceNode final : public ColorOpNode {
public:
    explicit ColorSpaceNode(const NodeParams& params)
        : ColorOpNode(params.decl()),
          from_(checkedName(params, "from")),
          to_(checkedName(params, "to")),
          fromWhere_(params.where("from")),
          toWhere_(params.where("to")) {}

private:
    ColorTransform makeTransform(const ImageInfo& input) const override {
        const std::string from = source(input);
        try {
            return ColorTransform(from, to_);
        } catch (const Error& e) {
            if (!from_.empty()) throw Error(e.message(), fromWhere_, id());
            const bool data = isDataColorSpace(*ocioConfig(), from);
            throw Error(e.message() + (data ? "; it is the colour space the input carries: say what its values are with from:" : ""),
                        toWhere_, id());
        }
    }

    std::string resultColorSpace(const ImageInfo& /*input*/) const override { return to_; }

    // The config's spelling of the colour space parameter `name`, checked before any input is
    // known so the error points at the parameter that is wrong; empty when not given.
    static std::string checkedName(const NodeParams& params, const std::string& name) {
        if (!params.has(name)) return "";
        const std::string text = params.string(name);
        return params.at(name, [&] { return requireColorSpace(*ocioConfig(), text); });
    }

    // `from:` when given: it overrides the input's tag, which is how data values (a raw image)
    // are declared to be colour.
    std::string source(const ImageInfo& input) const { return from_.empty() ? colorSpaceOf(input, *ocioConfig()) : from_; }

    std::string from_;  // empty: the input's own colour space
    std::string to_;
    SourceLocation fromWhere_, toWhere_;
};

}  // namespace

NodeType colorSpaceNodeType() {
    NodeType type;
    type.name = "ColorSpace";
    type.doc = "Converts R, G, B (or a lone grey channel) between two OpenColorIO colour spaces and "
               "tags the result with the new one; alpha and other channels pass unchanged. The config "
               "is $OCIO, else filmcomp's own (linear, sRGB, Rec.709, ACEScg, ACES2065-1, raw). An "
               "image tagged as data (raw) is converted only when `from:` says what its values are.";
    type.params = {
        ParamSpec::input("in", "the image to convert"),
        ParamSpec::string("from", {},
                          "colour space the input is in (oiio:ColorSpace, set by Read and every colour node)")
            .note("the input's"),
        ParamSpec::string("to", {}, "colour space to convert to, e.g. ACEScg").require(),
    };
    type.create = [](const NodeParams& params) { return std::make_unique<ColorSpaceNode>(params); };
    return type;
}

}  // namespace filmcomp::nodes
