#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// InMemory: pixels the embedding program hands in (MemoryImage), a source like Read.
NodeType inMemoryNodeType();
}  // namespace filmcomp::nodes
