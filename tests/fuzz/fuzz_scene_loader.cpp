// libFuzzer target for the scene loader (scripts/fuzz.sh builds and runs it).
//
// Each input is a scene file. Lines "#--set ID.KEY=VALUE" in it are applied as command-line
// overrides. The contract under test: parseScene() either returns a sound graph or throws
// filmcomp::Error, whatever the bytes; nothing else may escape, and nothing may crash, leak,
// overflow or hit undefined behaviour (the target is built with ASan + UBSan). A scene that loads
// is then validated like `filmcomp validate` does (every node's image description), and when it
// is small enough it is rendered, so the numeric code meets fuzzed parameters too.
//
// Relative file paths resolve in a folder of small fixtures (good, broken, missing files) made at
// start-up. Scenes naming device or process files are skipped: reading /dev/stdin would only
// block, and that is not a bug.
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace filmcomp;

namespace {

fs::path gFixtures;

void writeImage(const std::string& name, int w, int h, const std::vector<std::string>& channels, float value) {
    OIIO::ImageSpec spec(w, h, int(channels.size()), OIIO::TypeDesc::FLOAT);
    spec.channelnames = channels;
    OIIO::ImageBuf buf(spec);
    std::vector<float> fill(channels.size(), value);
    OIIO::ImageBufAlgo::fill(buf, fill);
    buf.write((gFixtures / name).string());
}

void writeBytes(const std::string& name, const std::string& bytes) { std::ofstream(gFixtures / name, std::ios::binary) << bytes; }

// The file names tests/bad_scenes/ uses, so its scenes are good seeds.
void makeFixtures() {
    gFixtures = fs::temp_directory_path() / ("filmcomp-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(gFixtures);
    fs::create_directories(gFixtures / "a_directory.exr");
    writeImage("plate.exr", 24, 16, {"R", "G", "B"}, 0.5f);
    writeImage("depth.exr", 24, 16, {"Z"}, 3.f);
    writeImage("depth_small.exr", 8, 8, {"Z"}, 3.f);
    writeImage("zonly.exr", 24, 16, {"Z"}, 2.f);
    writeImage("black_mask.exr", 8, 8, {"R"}, 0.f);
    writeImage("mask.exr", 16, 16, {"R"}, 1.f);
    writeImage("vectors.exr", 24, 16, {"u", "v"}, 1.5f);
    std::ifstream in(gFixtures / "plate.exr", std::ios::binary);
    std::ostringstream plate;
    plate << in.rdbuf();
    writeBytes("truncated.exr", plate.str().substr(0, plate.str().size() / 2));
    writeBytes("truncated_header.exr", plate.str().substr(0, 40));
    writeBytes("corrupt.exr", "v/1\x01" + std::string(500, '\x7f'));
    writeBytes("empty.exr", "");
    writeBytes("text.exr", "not an image\n");
    writeBytes("notes.txt", "a file\n");
}

bool dangerous(const std::string& s) {
    for (const char* bad : {"dev", "proc", "sys", "fd"})
        if (s.find(bad) != std::string::npos) return true;
    return false;
}

// True when any scalar of the YAML text (after unescaping) could name a device or process file.
bool namesDangerousFile(const YAML::Node& node) {
    switch (node.Type()) {
        case YAML::NodeType::Scalar: return dangerous(node.Scalar());
        case YAML::NodeType::Sequence:
            for (const auto& item : node)
                if (namesDangerousFile(item)) return true;
            return false;
        case YAML::NodeType::Map:
            for (const auto& kv : node)
                if (namesDangerousFile(kv.first) || namesDangerousFile(kv.second)) return true;
            return false;
        default: return false;
    }
}

bool skipped(const std::string& yaml) {
    try {
        return namesDangerousFile(YAML::Load(yaml));
    } catch (...) {
        return false;  // not YAML: parseScene reports that without opening any file
    }
}

double param(const NodeDecl& decl, const std::string& key, double fallback) {
    for (const auto& [k, v] : decl.params)
        if (k == key && v.isNumber()) return v.asNumber();
    return fallback;
}

bool has(const NodeDecl& decl, const std::string& key) {
    for (const auto& kv : decl.params)
        if (kv.first == key) return true;
    return false;
}

// Small images and small stains only: a fuzzer must not spend its time in legitimate big work.
bool cheapToRender(const Graph& graph, Engine& engine) {
    for (size_t i = 0; i < graph.size(); ++i) {
        const NodeDecl& d = graph.entry(i).decl;
        if (engine.info(d.id).dataWindow.area() > 64 * 64) return false;
        if (d.type == "Defocus") {
            if (param(d, "levels", 256) > 512) return false;
            if (param(d, "size", 0) > 64 || param(d, "max_size", 0) > 64) return false;
            if ((has(d, "curve") || has(d, "camera")) && !(has(d, "max_size") && param(d, "max_size", 1e9) <= 64)) return false;
        }
        if (d.type == "MotionBlur" && param(d, "length", 0) > 64) return false;
    }
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    makeFixtures();
    std::atexit([] {
        std::error_code ec;
        fs::remove_all(gFixtures, ec);
    });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<ParamOverride> overrides;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("#--set ", 0) != 0) continue;
        const std::string value = line.substr(7);
        if (skipped(value) || dangerous(value)) return 0;
        try {
            overrides.push_back(parseOverride(value));
        } catch (const Error&) {
        }
    }
    if (skipped(text)) return 0;
    try {
        LoadOptions load;
        load.overrides = overrides;
        const Scene scene = parseScene(text, "fuzz.yaml", gFixtures.string(), load);
        RenderOptions options;
        options.threads = 1;
        options.tileSize = 16;
        options.cache = std::make_shared<Cache>(size_t(16) << 20);
        options.settings.camera = scene.settings.camera;
        Engine engine(scene.graph, options);
        const Graph& graph = *scene.graph;
        for (size_t i = 0; i < graph.size(); ++i)
            if (!graph.entry(i).node->isOutput()) engine.info(graph.entry(i).decl.id);
        if (!cheapToRender(graph, engine)) return 0;
        for (size_t i = 0; i < graph.size(); ++i)
            if (!graph.entry(i).node->isOutput()) engine.render(graph.entry(i).decl.id);
    } catch (const Error&) {
        // The one way a bad scene may fail.
    }
    return 0;
}
