#pragma once
// Write: the sink that saves its input to an image file (EXR, TIFF, PNG, JPEG, DPX, HDR), atomically.
#include <filmcomp/node.h>

namespace filmcomp::nodes {

NodeType writeNodeType();

}  // namespace filmcomp::nodes
