#include "nodes/pointwise.h"

#include <cmath>

namespace filmcomp::nodes {

std::array<double, 4> rgbaParam(const NodeParams& params, const std::string& name, double alphaDefault) {
    std::vector<double> v = params.numbers(name);
    if (v.size() == 1) return {v[0], v[0], v[0], alphaDefault};
    if (v.size() == 3) return {v[0], v[1], v[2], alphaDefault};
    if (v.size() == 4) return {v[0], v[1], v[2], v[3]};
    params.fail(name, "expected 1, 3 (R, G, B) or 4 (R, G, B, A) numbers, got " + std::to_string(v.size()));
}

namespace {
constexpr const char* kFrameSize = "size";
}  // namespace

ParamSpec frameSizeSpec() {
    return ParamSpec::list(kFrameSize, Value::List{1920, 1080}, "frame width and height in pixels");
}

Box2i frameSize(const NodeParams& params) {
    std::vector<double> v = params.numbers(kFrameSize);
    if (v.size() != 2) params.fail(kFrameSize, "expected [width, height]");
    // 65536 per side: beyond that a frame is not an image but a mistake (and sizes overflow).
    for (double d : v)
        if (d < 1 || d > 65536 || d != std::floor(d))
            params.fail(kFrameSize, "width and height must be whole numbers from 1 to 65536");
    return {0, 0, int(v[0]), int(v[1])};
}

}  // namespace filmcomp::nodes
