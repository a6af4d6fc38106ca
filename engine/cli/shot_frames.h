#pragma once
// What `render`, `validate` and `farm submit` share: the options that shape the scene, and the
// frames of its shot with the files each writes.
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace filmcomp {

// Misuse of the command line: exit status 2, with the usage.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Error messages are one line of plain text whatever they quote (a scene's bytes, a library's
// message): line breaks and other control characters are shown escaped.
std::string oneLine(const std::string& text);

// Reads `flag` into `options` when it is one of the options that shape the scene (--set, --var,
// --frames, --missing-frames), taking its argument from `value`; false for any other flag. A
// malformed --set or --var is misuse (UsageError); a wrong frame list or policy is bad input
// (Error, exit status 1), as it is in a scene's settings.
bool readSceneOption(const std::string& flag, const std::function<std::string()>& value, LoadOptions& options);

// The whole number `text` given to `flag`, from `lo` to `hi`; else UsageError.
long parseWhole(const std::string& flag, const std::string& text, long lo, long hi);

struct FrameOutputs {
    std::optional<int> frame;  // none: the scene is a still
    std::vector<std::string> files;
};

// Builds the graph of every frame of the scene's shot (one at a time, none kept), so that values a
// node refuses at some frame, a missing input frame or two frames writing one file fail before
// anything renders; `check` is called with each frame and its graph for checks of the caller's own.
// Throws Cancelled once `cancel` is set (a shot may have a million frames).
std::vector<FrameOutputs> shotOutputs(const Scene& scene, const CancelToken* cancel = nullptr,
                                      const std::function<void(std::optional<int>, const Graph&)>& check = {});

}  // namespace filmcomp
