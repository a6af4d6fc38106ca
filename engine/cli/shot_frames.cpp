#include "engine/cli/shot_frames.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace filmcomp {

std::string oneLine(const std::string& text) {
    std::string out;
    for (char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n') out += "\\n";
        else if (u < 0x20 || u == 0x7f) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", u);
            out += hex;
        } else out += c;
    }
    return out;
}

bool readSceneOption(const std::string& flag, const std::function<std::string()>& value, LoadOptions& options) {
    if (flag != "--set" && flag != "--var" && flag != "--frames" && flag != "--missing-frames") return false;
    const std::string text = value();
    try {
        if (flag == "--set") options.overrides.push_back(parseOverride(text));
        else if (flag == "--var") {
            auto [name, given] = parseVariable(text);
            options.variables.insert_or_assign(name, given);
        } else if (flag == "--frames") options.frames = parseFrames(text);
        else options.missingFrames = parseMissingFrames(text);
    } catch (const Error& e) {
        if (flag == "--set" || flag == "--var") throw UsageError(e.what());
        throw Error(flag + " " + text + ": " + e.message());
    }
    return true;
}

long parseWhole(const std::string& flag, const std::string& text, long lo, long hi) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end || errno || v < lo || v > hi)
        throw UsageError(flag + " expects a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                         ", got '" + text + "'");
    return v;
}

std::vector<FrameOutputs> shotOutputs(const Scene& scene, const CancelToken* cancel,
                                      const std::function<void(std::optional<int>, const Graph&)>& check) {
    std::vector<std::optional<int>> frames(scene.settings.frames.begin(), scene.settings.frames.end());
    if (frames.empty()) frames.push_back(std::nullopt);
    std::vector<FrameOutputs> shot;
    std::map<std::string, int> writer;  // the frame writing each file, by fileIdentity()
    for (const std::optional<int>& frame : frames) {
        if (cancel && cancel->cancelled()) throw Cancelled();
        const std::shared_ptr<const Graph> graph = frame ? scene.graph->atFrame(*frame) : scene.graph;
        if (check) check(frame, *graph);
        FrameOutputs outputs{frame, {}};
        for (int n : graph->outputs())
            for (const std::string& file : graph->entry(size_t(n)).node->filesWritten()) {
                outputs.files.push_back(file);
                if (!frame) continue;
                auto [it, added] = writer.emplace(fileIdentity(file), *frame);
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
