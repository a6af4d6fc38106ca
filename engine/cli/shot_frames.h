#pragma once
// The frames of a scene's shot and the files each writes, shared by `render`, `validate` and
// `farm submit`.
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace filmcomp {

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
