// filmcomp command line: a thin client of the engine library.
#include "engine/cli/farm.h"

#include <filmcomp/engine.h>
#include <filmcomp/frames.h>
#include <filmcomp/output_file.h>
#include <filmcomp/scene.h>

#include "engine/cli/shot_frames.h"
#include "engine/progress_display.h"
#include "nodes/output_path.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

using namespace filmcomp;
using filmcomp::cli::ProgressMode;
using filmcomp::cli::ShotProgress;

namespace {

constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

const char* kUsage = R"(filmcomp - photographic depth-of-field compositor

usage:
  filmcomp render SCENE [--frames LIST] [--skip-existing] [--missing-frames error|black|hold]
                        [--threads N] [--tile-size N] [--stats FILE.json] [--set ID.KEY=VALUE ...]
                        [--var NAME=VALUE ...] [--progress bar|lines|none] [--timestamp] [--quiet] [-v]
  filmcomp validate SCENE [--frames LIST] [--set ID.KEY=VALUE ...] [--var NAME=VALUE ...]
  filmcomp graph SCENE          Graphviz dot of the scene on stdout
  filmcomp nodes                every node type with its parameters and defaults
  filmcomp --help

render options:
  --frames LIST     the frames of a shot: 1001-1100, 1-10x2 (every 2nd), 1,5,9, 1001-1010,1020
                    (default: the scene's settings.frames; none renders a still)
  --skip-existing   render only the frames whose outputs are missing (resuming a shot)
  --missing-frames  what a Read of a sequence gives for a missing frame: error (default), black,
                    or hold (the nearest earlier frame on disk)
  --var NAME=VALUE  ${NAME} in the scene's strings expands to VALUE (else to the environment's NAME)
  --progress MODE   bar (default on a terminal), lines (one line per frame, the default otherwise:
                    farm logs), none
  --threads N       worker threads (0 = all cores; default: the scene's settings.threads)
  --tile-size N     tile edge in pixels (default: the scene's settings.tile_size, else 128)
  --stats FILE      write per-node statistics as JSON, of every frame (never over the scene or a file it
                    reads or writes; a frame pattern such as #### gives one file per frame)
  --set ID.KEY=VAL  override a node parameter (VAL is YAML, e.g. --set blur.size=24)
  --timestamp       put the write time in EXR and TIFF headers (left out by default, so one
                    scene always gives byte-identical files)
  --quiet           no progress bar and no "wrote" lines; warnings and errors still show
  -v                print what each node decided (e.g. effects skipped as nil)

exit status: 0 success, 1 scene or render error, 2 command-line misuse
)";

struct Options {
    std::string command, scene, statsFile, progress;
    int threads = -1, tileSize = -1;
    bool quiet = false, verbose = false, timestamp = false, skipExisting = false;
    LoadOptions load;  // --set, --var, --frames, --missing-frames
};

int parseCount(const std::string& flag, const char* text, int lo, int hi) {
    char* end = nullptr;
    long v = std::strtol(text, &end, 10);
    if (!*text || *end || v < lo || v > hi)
        throw UsageError(flag + " expects a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                         ", got '" + text + "'");
    return int(v);
}

Options parseArgs(int argc, char** argv) {
    Options o;
    if (argc < 2) throw UsageError("missing command");
    o.command = argv[1];
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> const char* {
            if (i + 1 >= argc) throw UsageError(a + " needs a value");
            return argv[++i];
        };
        if (readSceneOption(a, next, o.load)) continue;
        if (a == "--threads") o.threads = parseCount(a, next(), 0, 1024);
        else if (a == "--tile-size") o.tileSize = parseCount(a, next(), 8, 4096);
        else if (a == "--stats") o.statsFile = next();
        else if (a == "--progress") o.progress = next();
        else if (a == "--skip-existing") o.skipExisting = true;
        else if (a == "--quiet" || a == "-q") o.quiet = true;
        else if (a == "--timestamp") o.timestamp = true;
        else if (a == "-v" || a == "--verbose") o.verbose = true;
        else if (!a.empty() && a[0] == '-') throw UsageError("unknown option '" + a + "'");
        else if (o.scene.empty()) o.scene = a;
        else throw UsageError("unexpected argument '" + a + "'");
    }
    if (o.command != "nodes" && o.scene.empty()) throw UsageError(o.command + " needs a scene file");
    return o;
}

std::string jsonString(const std::string& s) {
    std::ostringstream os;
    os << '"';
    for (char c : s) {
        if (c == '"' || c == '\\') os << '\\' << c;
        else if (static_cast<unsigned char>(c) < 0x20) os << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(c) << std::dec;
        else os << c;
    }
    return os.str() + '"';
}

// The "nodes" object of a render's statistics.
std::string nodesJson(const RenderStats& stats, const std::string& indent) {
    std::ostringstream os;
    os << "{";
    bool first = true;
    for (const auto& [id, s] : stats.nodes) {
        os << (first ? "\n" : ",\n") << indent << "  " << jsonString(id) << ": {\"tiles\": " << s.tiles
           << ", \"skipped_tiles\": " << s.skippedTiles << ", \"seconds\": " << std::setprecision(6) << s.seconds
           << ", \"notes\": [";
        for (size_t i = 0; i < s.notes.size(); ++i) os << (i ? ", " : "") << jsonString(s.notes[i]);
        os << "], \"counts\": {";
        bool firstCount = true;
        for (const auto& [event, n] : s.counts) {
            os << (firstCount ? "" : ", ") << jsonString(event) << ": " << n;
            firstCount = false;
        }
        os << "}}";
        first = false;
    }
    os << "\n" << indent << "}";
    return os.str();
}

struct FrameStats {
    std::optional<int> frame;
    RenderStats stats;
};

// --stats: a still's statistics, or the frames' rendered so far (rewritten after each frame, so
// an interrupted shot keeps what it did); a frame pattern in the name gives one file per frame.
void writeStats(const std::string& path, const std::vector<FrameStats>& frames) {
    auto still = [](const FrameStats& f) {
        std::ostringstream os;
        os << "{\n";
        if (f.frame) os << "  \"frame\": " << *f.frame << ",\n";
        os << "  \"nodes\": " << nodesJson(f.stats, "  ") << ",\n  \"seconds\": " << std::setprecision(6)
           << f.stats.seconds << "\n}\n";
        return os.str();
    };
    if (frames.empty()) return;
    const FrameStats& last = frames.back();
    if (!last.frame) return writeFileAtomically(path, still(last));
    if (hasFramePattern(path)) return writeFileAtomically(frameFile(path, *last.frame), still(last));
    std::ostringstream os;
    double seconds = 0;
    os << "{\n  \"frames\": [";
    for (size_t i = 0; i < frames.size(); ++i) {
        os << (i ? ",\n" : "\n") << "    {\"frame\": " << *frames[i].frame << ", \"seconds\": " << std::setprecision(6)
           << frames[i].stats.seconds << ", \"nodes\": " << nodesJson(frames[i].stats, "    ") << "}";
        seconds += frames[i].stats.seconds;
    }
    os << "\n  ],\n  \"seconds\": " << std::setprecision(6) << seconds << "\n}\n";
    writeFileAtomically(path, os.str());
}

// --stats must never replace what the render reads or makes, and must be writable (as a
// Write's file must): refused before anything runs, not after the render.
void checkStatsPath(const std::string& path, const Graph& g, const std::string& scenePath) {
    auto refuse = [&](const std::string& what) {
        throw Error("--stats " + path + ": would overwrite " + what);
    };
    if (const std::string why = nodes::whyCannotWrite(path); !why.empty())
        throw Error("--stats " + path + ": cannot write it: " + why);
    if (sameFile(path, scenePath)) refuse("the scene file");
    for (size_t i = 0; i < g.size(); ++i) {
        const Graph::Entry& e = g.entry(i);
        for (const std::string& file : e.node->filesRead())
            if (sameFile(path, file)) refuse("'" + file + "', which node '" + e.decl.id + "' reads");
        for (const std::string& file : e.node->filesWritten())
            if (sameFile(path, file)) refuse("'" + file + "', which node '" + e.decl.id + "' writes");
    }
}

bool allExist(const std::vector<std::string>& files) {
    std::error_code ec;
    return !files.empty() && std::all_of(files.begin(), files.end(), [&](const std::string& f) {
        return std::filesystem::exists(f, ec);
    });
}

RenderOptions renderOptions(const Options& o, const Scene& scene) {
    RenderOptions ro;
    ro.threads = o.threads >= 0 ? o.threads : scene.settings.threads;
    ro.tileSize = o.tileSize > 0 ? o.tileSize : scene.settings.tileSize;
    ro.cache = std::make_shared<Cache>(size_t(scene.settings.cacheMegabytes * 1024 * 1024));
    ro.maxImagePixels = scene.settings.maxImagePixels;
    ro.settings.camera = scene.settings.camera;
    ro.settings.fileTimestamps = o.timestamp;
    return ro;
}

// Data problems the render worked around (e.g. NaN pixels replaced) are warnings, always shown,
// --quiet or not: a farm log is where they matter most.
void warnAboutCounts(const Engine& engine, const std::string& ofFrame, ShotProgress& progress) {
    const Graph& g = engine.graph();
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        for (const auto& [event, n] : engine.stats().nodes.at(e.decl.id).counts)
            progress.message("filmcomp: warning" + ofFrame + ": node '" + e.decl.id + "' (" + e.decl.type +
                             "): " + std::to_string(n) + " " + event);
    }
}

void printVerbose(const Engine& engine, ShotProgress& progress) {
    const Graph& g = engine.graph();
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        const NodeStats& s = engine.stats().nodes.at(e.decl.id);
        std::ostringstream line;
        line << e.decl.id << " (" << e.decl.type << "): " << s.tiles << " tiles, " << s.skippedTiles << " skipped, "
             << std::fixed << std::setprecision(3) << s.seconds << " s";
        progress.message(line.str());
        for (const std::string& note : s.notes) progress.message("  " + e.decl.type + ": " + note);
    }
}

int render(const Options& o, const std::shared_ptr<const CancelToken>& cancel) {
    const ProgressMode mode = o.progress.empty() ? filmcomp::cli::defaultProgressMode(o.quiet, isatty(STDERR_FILENO))
                                                 : filmcomp::cli::parseProgressMode(o.progress);
    Scene scene = loadScene(o.scene, o.load);
    if (scene.graph->outputs().empty())
        throw Error("the scene has no output (Write) node to render", SourceLocation{o.scene, 0, 0});
    const std::vector<FrameOutputs> shot = shotOutputs(scene, cancel.get(), [&](std::optional<int> frame, const Graph& g) {
        if (!o.statsFile.empty()) checkStatsPath(frame ? frameFile(o.statsFile, *frame) : o.statsFile, g, o.scene);
    });
    RenderOptions ro = renderOptions(o, scene);
    ShotProgress progress(mode, shot.size());
    ro.progress = [&progress](double f) { progress.update(f); };
    ro.cancel = cancel;
    // One engine for the shot: each frame renders the graph at that frame, and what does not
    // depend on the frame (a still plate's tiles, the colour config, stains) is not made again.
    Engine engine(scene.graph, ro);
    std::vector<FrameStats> stats;
    for (const FrameOutputs& job : shot) {
        const std::optional<int> frame = job.frame;
        if (o.skipExisting && allExist(job.files)) {
            progress.skipFrame(frame, "its output exists");
            continue;
        }
        if (frame) engine.setFrame(*frame);
        progress.startFrame(frame);
        try {
            engine.renderOutputs();
        } catch (...) {
            stats.push_back({frame, engine.stats()});
            if (!o.statsFile.empty()) writeStats(o.statsFile, stats);
            throw;
        }
        stats.push_back({frame, engine.stats()});
        if (!o.statsFile.empty()) writeStats(o.statsFile, stats);
        progress.finishFrame(frame);
        warnAboutCounts(engine, frame ? " (frame " + std::to_string(*frame) + ")" : "", progress);
        if (o.verbose) printVerbose(engine, progress);
        if (!o.quiet)
            for (const std::string& file : job.files) progress.output("wrote " + file);
    }
    return 0;
}

int graphviz(const Options& o) {
    Scene scene = loadScene(o.scene, o.load);
    const Graph& g = *scene.graph;
    std::cout << "digraph filmcomp {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n";
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        std::cout << "  " << jsonString(e.decl.id) << " [label=" << jsonString(e.decl.id + "\\n" + e.decl.type) << "];\n";
    }
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        const auto slots = e.node->inputSlots();
        for (size_t s = 0; s < e.inputs.size(); ++s)
            if (e.inputs[s] >= 0)
                std::cout << "  " << jsonString(g.entry(size_t(e.inputs[s])).decl.id) << " -> " << jsonString(e.decl.id)
                          << " [label=" << jsonString(slots[s]) << "];\n";
    }
    std::cout << "}\n";
    return 0;
}

const char* kindName(ParamKind k) {
    switch (k) {
        case ParamKind::Number: return "number";
        case ParamKind::Integer: return "integer";
        case ParamKind::Bool: return "bool";
        case ParamKind::String: return "string";
        case ParamKind::Enum: return "choice";
        case ParamKind::List: return "list";
        case ParamKind::Map: return "map";
        case ParamKind::Input: return "node id";
        case ParamKind::Any: return "value";
    }
    return "value";
}

// What a parameter is when not given: its default, a computed one in words, or "-".
std::string defaultText(const ParamSpec& p) {
    if (!p.byDefault.isNull()) return p.byDefault.str();
    return p.defaultNote.empty() ? "-" : p.defaultNote;
}

// The values a parameter takes beyond its kind: its choices or its range; "" when any.
std::string valuesText(const ParamSpec& p) {
    if (p.choices.empty()) return p.rangeText();
    std::string text;
    for (const std::string& c : p.choices) text += (text.empty() ? "one of " : ", ") + c;
    return text;
}

int listNodes() {
    for (const NodeType& t : NodeRegistry::builtin().types()) {
        std::cout << t.name << "\n    " << t.doc << "\n";
        for (const ParamSpec& p : t.params) {
            std::cout << "    " << std::left << std::setw(16) << p.name << std::setw(9) << kindName(p.kind);
            std::cout << (p.required ? "required" : "default " + defaultText(p));
            if (!valuesText(p).empty()) std::cout << ", " << valuesText(p);
            std::cout << "  " << p.doc << "\n";
        }
        std::cout << "\n";
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
                      std::strcmp(argv[1], "help") == 0)) {
        std::cout << kUsage << "\nfarm:" << kFarmUsage;
        return 0;
    }
    if (argc >= 2 && std::strcmp(argv[1], "farm") == 0) return farmCommand(argc - 2, argv + 2);
    Options o;
    try {
        o = parseArgs(argc, argv);
        if (o.command != "render" && o.command != "validate" && o.command != "graph" && o.command != "nodes")
            throw UsageError("unknown command '" + o.command + "'");
    } catch (const UsageError& e) {
        std::cerr << "filmcomp: " << e.what() << "\n\n" << kUsage;
        return kExitUsage;
    } catch (const Error& e) {
        std::cerr << "filmcomp: error: " << oneLine(e.what()) << "\n";  // e.g. --frames 10-1
        return kExitError;
    }
    try {
        if (o.command == "render") {
            // Ctrl-C or a farm's kill stops the render, which leaves no half-written output behind.
            // Never destroyed: the handlers may run while the program ends.
            static CancelToken* const token = new CancelToken;
            cancelOnSignal(*token);
            return render(o, std::shared_ptr<const CancelToken>(token, [](const CancelToken*) {}));
        }
        if (o.command == "validate") {
            // Beyond parsing: every frame's graph, and every node's image description at each
            // frame (the Writes' too: their formats, channels and folders), so missing files,
            // channel mismatches and outputs that cannot be written are found without rendering.
            Scene scene = loadScene(o.scene, o.load);
            Engine engine(scene.graph, renderOptions(o, scene));
            for (const FrameOutputs& job : shotOutputs(scene)) {
                if (job.frame) engine.setFrame(*job.frame);
                const Graph& g = engine.graph();
                for (size_t i = 0; i < g.size(); ++i) engine.info(g.entry(i).decl.id);
            }
            std::cout << o.scene << ": ok\n";
            return 0;
        }
        if (o.command == "graph") return graphviz(o);
        return listNodes();
    } catch (const Cancelled&) {
        const int signal = cancellingSignal();
        std::cerr << "filmcomp: render cancelled by " << (signal ? strsignal(signal) : "request") << "\n";
        // Ended by the signal itself, as the shell expects of an interrupted program (130, 143).
        if (signal) {
            ::signal(signal, SIG_DFL);
            ::raise(signal);
        }
        return kExitError;
    } catch (const std::bad_alloc&) {
        std::cerr << "filmcomp: error: out of memory\n";
        return kExitError;
    } catch (const std::exception& e) {
        std::cerr << "filmcomp: error: " << oneLine(e.what()) << "\n";
        return kExitError;
    }
}
