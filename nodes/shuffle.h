#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Shuffle: builds a new channel list from input channels or constants.
NodeType shuffleNodeType();
}  // namespace filmcomp::nodes
