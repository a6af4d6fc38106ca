#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Flare: pixels brighter than a threshold emit star streaks and a soft glow.
NodeType flareNodeType();
}  // namespace filmcomp::nodes
