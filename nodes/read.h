#pragma once
// Read: an image file (EXR, TIFF, PNG, JPEG, anything OpenImageIO reads) brought into the working
// colour space.
#include <filmcomp/node.h>

namespace filmcomp::nodes {

NodeType readNodeType();

}  // namespace filmcomp::nodes
