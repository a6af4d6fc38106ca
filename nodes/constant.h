#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Constant: a flat RGBA colour over a frame of the given size.
NodeType constantNodeType();
}  // namespace filmcomp::nodes
