#pragma once
// Whether an output file can be written where it is asked for, found by looking only: so that
// `validate` reports what `render` would, and a render fails before it computes anything.
#include <string>

namespace filmcomp::nodes {

// Why `target` could not be written as TemporaryOutput writes it (the folders it lacks created,
// a file made beside it, then renamed over it), e.g. "Is a directory"; "" when nothing in the way
// shows. Creates and changes nothing. What only trying shows (a full disk, a file system that
// refuses the name) is still TemporaryOutput's to report.
std::string whyCannotWrite(const std::string& target);

}  // namespace filmcomp::nodes
