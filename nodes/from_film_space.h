#pragma once
#include <filmcomp/node.h>

namespace filmcomp::nodes {
// FromFilmSpace: back to pixel values, I = F^-1(accumulated / film.L); drops film.L.
NodeType fromFilmSpaceNodeType();
}  // namespace filmcomp::nodes
