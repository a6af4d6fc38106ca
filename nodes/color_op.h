#pragma once
// The shape shared by nodes that pass their input's colour through one OpenColorIO transform
// (ColorSpace, OCIODisplay): the transform depends on the colour space the input carries, so it
// is checked in info() (errors before anything renders), built once per render in prepare(), and
// applied to the colour channels of each tile; the output carries the transform's target space.
#include "nodes/color_transform.h"

#include <filmcomp/node.h>


namespace filmcomp::nodes {

class ColorOpNode : public Node {
public:
    using Node::Node;

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const final;
    PlanPtr prepare(PrepareContext& ctx) const final;
    void compute(TileContext& ctx, const Plan& plan) const final;

protected:
    // Throws Error (at the parameter to blame) when the input cannot be converted.
    virtual ColorTransform makeTransform(const ImageInfo& input) const = 0;
    virtual std::string resultColorSpace(const ImageInfo& input) const = 0;
};

}  // namespace filmcomp::nodes
