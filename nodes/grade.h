#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Grade: out = (in * gain + offset) ^ (1 / gamma), per channel.
NodeType gradeNodeType();
}  // namespace filmcomp::nodes
