#pragma once
// Shots: lists of frames and frame-numbered file names (image sequences).
#include <filmcomp/api.h>
#include <filmcomp/error.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace filmcomp {

// What a Read of an image sequence does when a frame's file is missing: fail naming the frame
// and the file, give black (the size and channels of the nearest frame on disk), or hold the
// nearest earlier frame on disk (the nearest later one before the first), as Nuke's Read does.
enum class MissingFrames { Error, Black, Hold };
FILMCOMP_API MissingFrames parseMissingFrames(const std::string& text);  // "error" | "black" | "hold"; throws Error

// More frames than any shot has (an hour at 240 fps is 864000): a typo, not a wish.
constexpr size_t kMaxFrames = 1'000'000;

// The frames of a frame list, in the order written: "1001-1100", "1-10x2" (every 2nd),
// "1,5,9", "1001-1010,1020", "-5--1" and "-3-3" (negative frames), "7". Spaces around the
// items are allowed. Throws Error (naming the list) for an empty list or item, an end before its
// start ("10-1"), a number or step that is not a whole number ("1-x", "1-10x0"), a frame listed
// twice, or more than kMaxFrames frames.
FILMCOMP_API std::vector<int> parseFrames(const std::string& list);

// Whether a file name holds a frame number pattern (in its name, not in its folders):
//   "####", "@@@@"  one character per digit of padding (Nuke; one alone is unpadded)
//   "%d", "%04d"    printf's
//   "$F", "$F4"     Houdini's
FILMCOMP_API bool hasFramePattern(const std::string& path);

// `path` with every frame pattern replaced by `frame`, padded as printf pads ("-005" for -5 with
// "####"). A path without a pattern is returned unchanged.
FILMCOMP_API std::string frameFile(const std::string& path, int frame);

// The frames of `pattern` whose files exist now, ascending (its folder is listed); {} without a
// pattern or when the folder is missing.
FILMCOMP_API std::vector<int> framesOnDisk(const std::string& pattern);

}  // namespace filmcomp
