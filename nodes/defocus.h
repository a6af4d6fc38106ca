#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// Defocus: the paper's depth-of-field scatter. Every source pixel adds its value through an
// aperture-shaped stain whose diameter comes from its depth (artist curve or thin-lens camera)
// or is constant. Exact: equal to the brute-force splat, independent of tiles and threads.
NodeType defocusNodeType();
}  // namespace filmcomp::nodes
