// filmcomp command line: a thin client of the engine library.
#include "engine/cli/farm.h"

#include <filmcomp/engine.h>
#include <filmcomp/frames.h>
#include <filmcomp/output_file.h>
#include <filmcomp/scene.h>
#include <filmcomp/version.h>

#include "engine/cli/shot_frames.h"
#include "engine/cli/progress_display.h"
#include "engine/cli/usage.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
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
using filmcomp::cli::Command;
using filmcomp::cli::ProgressMode;
using filmcomp::cli::ShotProgress;

namespace {

constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

struct Options {
    std::string scene, statsFile, progress;
    int threads = -1, tileSize = -1;
    bool quiet = false, verbose = false, timestamp = false, skipExisting = false;
    LoadOptions load;  // --set, --var, --frames, --missing-frames
};

// The options of render, validate and graph; each takes those its usage lists.
Options parseArgs(const Command& command, const std::vector<std::string>& args) {
    Options o;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a.empty() || a[0] != '-') {
            if (!o.scene.empty()) throw UsageError("unexpected argument '" + a + "'");
            o.scene = a;
            continue;
        }
        const std::string& flag = cli::optionOf(command, a).name();
        auto next = [&]() -> std::string {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            return args[++i];
        };
        if (readSceneOption(flag, next, o.load)) continue;
        if (flag == "--threads") o.threads = int(parseWhole(flag, next(), 0, 1024));
        else if (flag == "--tile-size") o.tileSize = int(parseWhole(flag, next(), 8, 4096));
        else if (flag == "--stats") o.statsFile = next();
        else if (flag == "--progress") o.progress = next();
        else if (flag == "--skip-existing") o.skipExisting = true;
        else if (flag == "--quiet") o.quiet = true;
        else if (flag == "--timestamp") o.timestamp = true;
        else if (flag == "--verbose") o.verbose = true;
        else throw std::logic_error(command.name + " lists " + flag + " but does not read it");
    }
    if (o.scene.empty()) throw UsageError("needs a scene file");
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
    if (const std::string why = whyCannotWrite(path); !why.empty())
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

// `lines` as a DOT quoted string: quotes and backslashes escaped, so ids and file names show as
// written, and the lines joined by \n, where a Graphviz label breaks.
std::string dotString(const std::vector<std::string>& lines) {
    std::string out = "\"";
    for (const std::string& line : lines) {
        if (&line != &lines.front()) out += "\\n";
        for (char c : line) {
            if (c == '"' || c == '\\') out += '\\';
            out += c == '\n' ? std::string("\\n") : std::string(1, c);
        }
    }
    return out + '"';
}

// Nodes labelled with their id, type and the files they read or write (those in the scene's
// folder relative to it, as the scene names them; others as resolved); edges with the input slot
// they feed.
int graphviz(const Options& o) {
    Scene scene = loadScene(o.scene, o.load);
    const Graph& g = *scene.graph;
    const std::filesystem::path sceneFolder = std::filesystem::path(o.scene).parent_path();
    std::cout << "digraph filmcomp {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n"
                 "  edge [fontname=\"Helvetica\"];\n";
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        std::vector<std::string> label = {e.decl.id, e.decl.type};
        for (const auto& files : {e.node->filesRead(), e.node->filesWritten()})
            for (const std::string& file : files) {
                const std::filesystem::path inFolder = std::filesystem::path(file).lexically_relative(sceneFolder);
                label.push_back(!inFolder.empty() && *inFolder.begin() != ".." ? inFolder.string() : file);
            }
        std::cout << "  " << dotString({e.decl.id}) << " [label=" << dotString(label) << "];\n";
    }
    for (size_t i = 0; i < g.size(); ++i) {
        const auto& e = g.entry(i);
        const auto slots = e.node->inputSlots();
        for (size_t s = 0; s < e.inputs.size(); ++s)
            if (e.inputs[s] >= 0)
                std::cout << "  " << dotString({g.entry(size_t(e.inputs[s])).decl.id}) << " -> "
                          << dotString({e.decl.id}) << " [label=" << dotString({slots[s]}) << "];\n";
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

// The types `names` asks for, in that order (every type when none). A name that is no type is an
// Error listing the types, with the one it spells in other letter case, if any.
std::vector<const NodeType*> selectTypes(const std::vector<std::string>& names) {
    const std::vector<NodeType>& all = NodeRegistry::builtin().types();
    std::vector<const NodeType*> selected;
    if (names.empty())
        for (const NodeType& t : all) selected.push_back(&t);
    auto lower = [](std::string text) {
        for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
        return text;
    };
    for (const std::string& name : names) {
        if (const NodeType* t = NodeRegistry::builtin().find(name)) {
            selected.push_back(t);
            continue;
        }
        std::string hint;
        std::vector<std::string> known;
        for (const NodeType& t : all) {
            known.push_back(t.name);
            if (lower(t.name) == lower(name)) hint = " (did you mean " + t.name + "?)";
        }
        throw Error("nodes: no node type '" + name + "'" + hint + "; the types are " + listed(known));
    }
    return selected;
}

int listNodes(const Command& command, const std::vector<std::string>& args) {
    std::vector<std::string> names;
    bool namesOnly = false;
    for (const std::string& a : args) {
        if (a.empty() || a[0] != '-') names.push_back(a);
        else if (cli::optionOf(command, a).name() == "--names") namesOnly = true;
    }
    for (const NodeType* t : selectTypes(names)) {
        std::cout << t->name << "\n";
        if (namesOnly) continue;
        std::cout << "    " << t->doc << "\n";
        for (const ParamSpec& p : t->params) {
            std::cout << "    " << std::left << std::setw(16) << p.name << std::setw(9) << kindName(p.kind);
            std::cout << (p.required ? "required" : "default " + defaultText(p));
            if (!valuesText(p).empty()) std::cout << ", " << valuesText(p);
            std::cout << "  " << p.doc << "\n";
        }
        std::cout << "\n";
    }
    return 0;
}

// Beyond parsing: every frame's graph, and every node's image description at each frame (the
// Writes' too: their formats, channels and folders), so missing files, channel mismatches and
// outputs that cannot be written are found without rendering.
int validate(const Options& o) {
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

// The arguments of a command that takes no options; UsageError for an option.
const std::vector<std::string>& operands(const Command& command, const std::vector<std::string>& args) {
    for (const std::string& a : args)
        if (!a.empty() && a[0] == '-') cli::optionOf(command, a);
    return args;
}

int help(const Command& command, const std::vector<std::string>& args) {
    std::string topic;
    for (const std::string& word : operands(command, args)) topic += (topic.empty() ? "" : " ") + word;
    if (topic.empty()) {
        std::cout << cli::overview();
        return 0;
    }
    const std::optional<std::string> text = cli::usageOf(topic);
    if (!text) throw UsageError("no command '" + topic + "'");
    std::cout << *text;
    return 0;
}

int run(const Command& command, const std::vector<std::string>& args) {
    const std::string& name = command.name;
    if (name == "help") return help(command, args);
    if (name == "version") {
        if (!operands(command, args).empty()) throw UsageError("unexpected argument '" + args.front() + "'");
        std::cout << "filmcomp " << version() << "\n";
        return 0;
    }
    if (name == "nodes") return listNodes(command, args);
    if (name == "farm submit") return farmSubmit(command, args);
    if (name == "farm status") return farmStatus(operands(command, args));
    const Options o = parseArgs(command, args);
    if (name == "validate") return validate(o);
    if (name == "graph") return graphviz(o);
    // Ctrl-C or a farm's kill stops the render, which leaves no half-written output behind.
    // Never destroyed: the handlers may run while the program ends.
    static CancelToken* const token = new CancelToken;
    cancelOnSignal(*token);
    return render(o, std::shared_ptr<const CancelToken>(token, [](const CancelToken*) {}));
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv + 1, argv + argc);
    std::string topic;  // the command (or group: farm) whose usage a misuse is shown; "" = all
    try {
        if (args.empty()) throw UsageError("missing command");
        std::string name = cli::isHelpFlag(args[0]) ? "help" : args[0] == "--version" ? "version" : args[0];
        size_t words = 1;  // in the command's name
        if (name == "farm") {
            topic = name;
            if (args.size() < 2) throw UsageError("needs a command: submit or status");
            if (cli::isHelpFlag(args[1])) {
                std::cout << *cli::usageOf(topic);
                return 0;
            }
            name += " " + args[1];
            words = 2;
        }
        const Command* command = cli::findCommand(name);
        if (!command) throw UsageError("unknown command '" + args[words - 1] + "'");
        topic = command->name;
        const std::vector<std::string> rest(args.begin() + long(words), args.end());
        // Asked for anywhere among the arguments, help wins over whatever else is wrong with them:
        // whoever asks does not know the rest yet.
        if (std::any_of(rest.begin(), rest.end(), cli::isHelpFlag)) {
            std::cout << *cli::usageOf(topic);
            return 0;
        }
        return run(*command, rest);
    } catch (const UsageError& e) {
        std::cerr << "filmcomp: " << (topic.empty() ? "" : topic + ": ") << e.what() << "\n\n"
                  << (topic.empty() ? cli::overview() : *cli::usageOf(topic));
        return kExitUsage;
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
