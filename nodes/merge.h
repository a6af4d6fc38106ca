#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Merge: combines A (`in`) with B (`b`): over, plus or multiply, with premultiplied alpha.
NodeType mergeNodeType();
}  // namespace filmcomp::nodes
