#pragma once
// Scene files: YAML documents declaring a graph (see README "Scene file reference").
#include <filmcomp/api.h>
#include <filmcomp/graph.h>

#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <string>
#include <vector>

namespace filmcomp {

struct FILMCOMP_API SceneSettings {
    int tileSize = 128;
    int threads = 0;  // 0 = all cores
    double cacheMegabytes = 1024;
    int64_t maxImagePixels = int64_t(1) << 28;  // see RenderOptions::maxImagePixels
    Value camera;     // settings.camera, for ops that say `camera: scene` (may be keyframed)
    std::vector<int> frames;  // settings.frames: the shot's frames, none for a still
    MissingFrames missingFrames = MissingFrames::Error;  // settings.missing_frames
};

struct FILMCOMP_API Scene {
    std::string path;
    SceneSettings settings;  // with what LoadOptions override
    // Built at the first of settings.frames (Graph::atFrame gives the others); a still's has none.
    std::shared_ptr<const Graph> graph;
};

// A `--set ID.KEY=VALUE` override; VALUE is parsed as YAML (so `[1, 2]` is a list).
struct FILMCOMP_API ParamOverride {
    std::string nodeId;
    std::string key;
    std::string valueText;
};
FILMCOMP_API ParamOverride parseOverride(const std::string& text);  // throws Error on "ID.KEY=VALUE" misuse

// What the command line adds to a scene file.
struct FILMCOMP_API LoadOptions {
    std::vector<ParamOverride> overrides;
    // ${NAME} in the scene's strings expands to variables[NAME], else to the environment's NAME;
    // an undefined one is an error where it is used.
    std::map<std::string, std::string> variables;
    std::optional<std::vector<int>> frames;           // replaces settings.frames
    std::optional<MissingFrames> missingFrames;       // replaces settings.missing_frames
};

// "NAME=VALUE" of --var; throws Error on misuse.
FILMCOMP_API std::pair<std::string, std::string> parseVariable(const std::string& text);

FILMCOMP_API Scene loadScene(const std::string& path, const LoadOptions& options = {});
FILMCOMP_API Scene parseScene(const std::string& yamlText, const std::string& displayName, const std::string& baseDir,
                 const LoadOptions& options = {});

}  // namespace filmcomp
