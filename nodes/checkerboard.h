#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Checkerboard: alternating squares of two colours, for tests and examples.
NodeType checkerboardNodeType();
}  // namespace filmcomp::nodes
