#include "nodes/motion_path.h"

#include "nodes/channels.h"
#include "nodes/kernels/segment.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace filmcomp::nodes {

Shutter readShutter(const Value& v) {
    std::vector<double> s = v.asNumbers();
    if (s.size() != 2 || !std::isfinite(s[0]) || !std::isfinite(s[1]) || s[1] < s[0])
        throw Error("shutter is [open, close] in frames with open <= close", v.where);
    // Times this far out keep a path's end points (any finite float vector times a time) finite.
    if (std::max(std::fabs(s[0]), std::fabs(s[1])) > kMaxShutterFrames)
        throw Error("shutter times are within +-" + std::to_string(int(kMaxShutterFrames)) + " frames of the frame", v.where);
    return {s[0], s[1]};
}

ParamSpec vectorChannelsSpec() {
    return ParamSpec::list("vector_channels", Value::List{"u", "v"}, "names of the vector channels");
}

ParamSpec shutterSpec(const std::string& more) {
    return ParamSpec::list("shutter", Value::List{-0.25, 0.25},
                           "[open, close] in frames: the default centres the streak on the pixel, [0, 0.5] puts it "
                           "ahead" + more);
}

std::vector<std::string> readVectorChannels(const NodeParams& p) {
    std::vector<std::string> names;
    for (const Value& name : p.value("vector_channels").asList()) names.push_back(name.asString());
    if (names.size() != 2) p.fail("vector_channels", "expected two channel names [u, v]");
    return names;
}

std::string findVectorChannels(const ImageInfo& info, const std::vector<std::string>& names, int& u, int& v) {
    u = info.channelIndex(names[0]);
    v = info.channelIndex(names[1]);
    if (u >= 0 && v >= 0) return "";
    return noChannel("the vectors input", names[u < 0 ? 0 : 1], info) + ": vector_channels names the two holding the motion";
}

PixelMotion pixelMotion(const float* px, int u, int v) {
    PixelMotion m{px[u], px[v], 0};
    if (!std::isfinite(m.u) || !std::isfinite(m.v)) m.u = m.v = 0;  // no motion where vectors are broken
    uint32_t bu, bv;
    std::memcpy(&bu, &m.u, 4);
    std::memcpy(&bv, &m.v, 4);
    m.key = (uint64_t(bu) << 32) | bv;
    return m;
}

// The margin keeps a path pathStain() finds a pixel long, by rounding, out of reach 0.
int pathReach(const Shutter& shutter, double speed) {
    if (speed * shutter.duration() < 1 - 1e-6) return 0;
    const double extent = speed * std::max(std::fabs(shutter.open), std::fabs(shutter.close));
    return int(std::min(std::ceil(extent) + 1, kernels::kMaxStainDiameter));
}

kernels::Stain pathStain(const Shutter& shutter, double dx, double dy, double limit) {
    double ax = dx * shutter.open, ay = dy * shutter.open, bx = dx * shutter.close, by = dy * shutter.close;
    if (std::max(std::fabs(bx - ax), std::fabs(by - ay)) < 1) return kernels::identityStain();
    const double far = std::max({std::fabs(ax), std::fabs(ay), std::fabs(bx), std::fabs(by)});
    if (far > limit) {
        const double s = limit / far;
        ax *= s, ay *= s, bx *= s, by *= s;
    }
    return kernels::segmentStain(ax, ay, bx, by, [](double) { return 1.0f; });
}

}  // namespace filmcomp::nodes
