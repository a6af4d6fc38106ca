#pragma once
// OCIODisplay: an OpenColorIO display/view transform (e.g. sRGB / Standard), as Nuke's node of
// that name and its Viewer apply, for images meant to be looked at.
#include <filmcomp/node.h>

namespace filmcomp::nodes {

NodeType ocioDisplayNodeType();

}  // namespace filmcomp::nodes
