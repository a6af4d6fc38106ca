#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// MotionBlur: every pixel scatters along the path it travels while the shutter is open.
NodeType motionBlurNodeType();
}  // namespace filmcomp::nodes
