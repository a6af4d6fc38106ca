#pragma once
// ColorSpace: converts the colour channels of its input between two OpenColorIO colour spaces.
#include <filmcomp/node.h>

namespace filmcomp::nodes {

NodeType colorSpaceNodeType();

}  // namespace filmcomp::nodes
