#include "nodes/ocio_display.h"

#include "nodes/color_op.h"

#include <memory>

namespace filmcomp::nodes {
namespace {

class OcioDisplayNode final : public ColorOpNode {
public:
    explicit OcioDisplayNode(const NodeParams& params)
        : ColorOpNode(params.decl()), displayView_(displayViewParam(params)), where_(params.where("display")) {}

private:
    // Names are checked (and defaults resolved) before any input is known.
    static DisplayView displayViewParam(const NodeParams& params) {
        const DisplayView asked = displayViewParams(params);
        return params.at(params.has("view") ? "view" : "display", [&] { return resolveDisplayView(*ocioConfig(), asked); });
    }

    ColorTransform makeTransform(const ImageInfo& input) const override {
        try {
            return ColorTransform(colorSpaceOf(input, *ocioConfig()), displayView_);
        } catch (const Error& e) {
            throw Error(e.message() + " (convert it with a ColorSpace node with from: first)", where_, id());
        }
    }

    std::string resultColorSpace(const ImageInfo& /*input*/) const override {
        return displayViewColorSpace(*ocioConfig(), displayView_);
    }

    DisplayView displayView_;
    SourceLocation where_;
};

}  // namespace

NodeType ocioDisplayNodeType() {
    NodeType type;
    type.name = "OCIODisplay";
    type.doc = "Applies an OpenColorIO display/view transform to R, G, B (or a lone grey channel) from "
               "the colour space the input carries, and tags the result with the view's colour space, so "
               "a Write with colorspace: auto stores it as it is. Alpha and other channels pass unchanged.";
    type.params = {
        ParamSpec::input("in", "the image to show"),
        ParamSpec::string("display", {}, "OCIO display, e.g. sRGB").note("the config's default display"),
        ParamSpec::string("view", {}, "view of that display, e.g. Standard").note("the display's default view"),
    };
    type.create = [](const NodeParams& params) { return std::make_unique<OcioDisplayNode>(params); };
    return type;
}

}  // namespace filmcomp::nodes
