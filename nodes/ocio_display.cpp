#include "nodes/ocio_display.h"

#include "nodes/color_op.h"

#include <memory>

namespace filmcomp::nodes {
namespace {

class OcioDisplayNode final : public ColorOpNode {
public:
    explicit OcioDisplayNode(const NodeDecl& decl) : OcioDisplayNode(decl, NodeParams(decl)) {}

private:
    OcioDisplayNode(const NodeDecl& decl, const NodeParams& params)
        : ColorOpNode(decl), displayView_(displayViewParam(params)), where_(params.where("display")) {}

    // Names are checked (and defaults resolved) before any input is known.
    static DisplayView displayViewParam(const NodeParams& params) {
        const DisplayView asked{params.string("display", ""), params.string("view", "")};
        return atParam(params, params.has("view") ? "view" : "display",
                       [&] { return resolveDisplayView(*ocioConfig(), asked); });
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
        {"in", ParamKind::Input, "", "the image to show", true, {}},
        {"display", ParamKind::String, "", "OCIO display, e.g. sRGB; default: the config's default display",
         false, {}},
        {"view", ParamKind::String, "", "view of that display, e.g. Standard; default: the display's default view",
         false, {}},
    };
    type.create = [](const NodeDecl& decl) { return std::make_unique<OcioDisplayNode>(decl); };
    return type;
}

}  // namespace filmcomp::nodes
