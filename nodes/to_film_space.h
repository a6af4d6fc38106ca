#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// ToFilmSpace: the paper's conversion into "exposure" space. L = luminance(R, G, B); each of
// R, G, B becomes L * F(channel), A becomes L * A, and L travels in a new channel film.L.
NodeType toFilmSpaceNodeType();
}  // namespace filmcomp::nodes
