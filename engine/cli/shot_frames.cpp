#include "engine/cli/shot_frames.h"

#include <filesystem>
#include <map>

namespace filmcomp {

std::vector<FrameOutputs> shotOutputs(const Scene& scene, const CancelToken* cancel,
                                      const std::function<void(std::optional<int>, const Graph&)>& check) {
    std::vector<std::optional<int>> frames(scene.settings.frames.begin(), scene.settings.frames.end());
    if (frames.empty()) frames.push_back(std::nullopt);
    std::vector<FrameOutputs> shot;
    std::map<std::string, int> writer;  // the frame writing each file, by its absolute path
    for (const std::optional<int>& frame : frames) {
        if (cancel && cancel->cancelled()) throw Cancelled();
        const std::shared_ptr<const Graph> graph = frame ? scene.graph->atFrame(*frame) : scene.graph;
        if (check) check(frame, *graph);
        FrameOutputs outputs{frame, {}};
        for (int n : graph->outputs())
            for (const std::string& file : graph->entry(size_t(n)).node->filesWritten()) {
                outputs.files.push_back(file);
                if (!frame) continue;
                std::error_code ec;
                const std::string id = std::filesystem::weakly_canonical(std::filesystem::absolute(file), ec).string();
                auto [it, added] = writer.emplace(id, *frame);
                if (!added) {
                    const Graph::Entry& e = graph->entry(size_t(n));
                    throw Error("frames " + std::to_string(it->second) + " and " + std::to_string(*frame) +
                                    " both write '" + file + "' (put a frame pattern such as #### in its name)",
                                NodeParams(e.decl).where("file"), e.decl.id);
                }
            }
        shot.push_back(std::move(outputs));
    }
    return shot;
}

}  // namespace filmcomp
