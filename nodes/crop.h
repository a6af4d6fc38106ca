#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Crop: limits the data window to a box, optionally making the box the new frame.
NodeType cropNodeType();
}  // namespace filmcomp::nodes
