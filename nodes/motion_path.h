#pragma once
// What the ops that expose motion share (MotionBlur, and Defocus with vectors): the shutter
// interval, the vector channels, and the rasterised path a pixel travels while the shutter is
// open. One definition, so a pixel moving (u, v) takes the same path in both.
#include <filmcomp/node.h>

#include "nodes/kernels/stain.h"

#include <cstdint>
#include <string>
#include <vector>

namespace filmcomp::nodes {

struct Shutter {
    double open = 0, close = 0;  // in frames
    double duration() const { return close - open; }
};

// [open, close] in frames, open <= close, both within kMaxShutterFrames; an Error at the value
// otherwise.
constexpr double kMaxShutterFrames = 1000;
Shutter readShutter(const Value& v);

// The parameters `vector_channels` and `shutter`, as both ops document them (`more`: what the
// op adds about its shutter).
ParamSpec vectorChannelsSpec();
ParamSpec shutterSpec(const std::string& more = "");
// `vector_channels`: exactly two names [u, v].
std::vector<std::string> readVectorChannels(const NodeParams& p);

// The indices of the two vector channels in `info`; "" when both exist, else what is missing.
std::string findVectorChannels(const ImageInfo& info, const std::vector<std::string>& names, int& u, int& v);

// A pixel's motion in px per frame as the vectors input holds it (+v up on screen), with the
// exact bits of both as a key: pixels moving alike share one rasterised path. Non-finite
// vectors are no motion.
struct PixelMotion {
    float u = 0, v = 0;
    uint64_t key = 0;
};
PixelMotion pixelMotion(const float* vectorPixel, int u, int v);

// How far a pixel moving `speed` pixels per frame reaches: 0 for a path shorter than a pixel,
// which leaves its pixel untouched.
int pathReach(const Shutter& shutter, double speed);

// The path of a pixel moving (dx, dy) pixels per frame (image coordinates, y down) during the
// shutter interval; a path shorter than one pixel is the identity. A path reaching farther than
// `limit` px is shortened to it.
kernels::Stain pathStain(const Shutter& shutter, double dx, double dy, double limit);

}  // namespace filmcomp::nodes
