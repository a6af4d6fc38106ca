#pragma once
// Scene files: YAML documents declaring a graph (see README "Scene file reference").
#include <filmcomp/graph.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace filmcomp {

struct SceneSettings {
    int tileSize = 128;
    int threads = 0;  // 0 = all cores
    double cacheMegabytes = 1024;
    int64_t maxImagePixels = int64_t(1) << 28;  // see RenderOptions::maxImagePixels
    Value camera;     // settings.camera, for ops that say `camera: scene`
};

struct Scene {
    std::string path;
    SceneSettings settings;
    std::shared_ptr<const Graph> graph;
};

// A `--set ID.KEY=VALUE` override; VALUE is parsed as YAML (so `[1, 2]` is a list).
struct ParamOverride {
    std::string nodeId;
    std::string key;
    std::string valueText;
};
ParamOverride parseOverride(const std::string& text);  // throws Error on "ID.KEY=VALUE" misuse

Scene loadScene(const std::string& path, const std::vector<ParamOverride>& overrides = {});
Scene parseScene(const std::string& yamlText, const std::string& displayName,
                 const std::string& baseDir, const std::vector<ParamOverride>& overrides = {});

}  // namespace filmcomp
