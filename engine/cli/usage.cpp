#include "engine/cli/usage.h"

#include "engine/cli/shot_frames.h"

#include <filmcomp/version.h>

#include <algorithm>
#include <cctype>
#include <sstream>

namespace filmcomp::cli {
namespace {

constexpr size_t kWidth = 100;     // columns of the printed usage
constexpr size_t kHelpColumn = 24;  // where option descriptions start

const char* const kExitStatus = "exit status: 0 success, 1 scene or render error, 2 command-line misuse";

// The options that shape the scene, read by readSceneOption() for every command that loads one.
const Option kFrames{{"--frames"}, "LIST",
                     "the frames of a shot: 1001-1100, 1-10x2 (every 2nd), 1,5,9, 1001-1010,1020 (default: the "
                     "scene's settings.frames; none: a still)"};
const Option kMissingFrames{{"--missing-frames"}, "error|black|hold",
                            "what a Read of a sequence gives for a missing frame: error (the default), black, or "
                            "hold (the nearest earlier frame on disk)"};
const Option kSet{{"--set"}, "ID.KEY=VALUE",
                  "override a node's parameter, or with ID settings a scene setting; VALUE is YAML (--set "
                  "blur.size=24, --set settings.threads=1, --set settings.camera.focus_distance=2)",
                  true};
const Option kVar{{"--var"}, "NAME=VALUE",
                  "${NAME} in the scene's strings expands to VALUE (else to the environment's NAME)", true};
const Option kThreads{{"--threads"}, "N", "worker threads (0 = all cores; default: the scene's settings.threads)"};
const Option kTileSize{{"--tile-size"}, "N", "tile edge in pixels (default: the scene's settings.tile_size, else 128)"};

const std::vector<Command>& commands() {
    static const std::vector<Command> all = {
        {"render", "SCENE", "render the scene's Write nodes, at every frame of its shot",
         {kFrames, kMissingFrames, kSet, kVar,
          {{"--skip-existing"}, "", "render only the frames whose outputs are missing (resuming a shot)"},
          kThreads, kTileSize,
          {{"--stats"}, "FILE",
           "write per-node statistics as JSON, of every frame (never over the scene or a file it reads or "
           "writes; a frame pattern such as #### gives one file per frame)"},
          {{"--progress"}, "bar|lines|none",
           "bar (the default on a terminal), lines (one line per frame, the default otherwise: farm logs), none"},
          {{"--timestamp"}, "",
           "put the write time in EXR and TIFF headers (left out by default, so one scene always gives "
           "byte-identical files)"},
          {{"-q", "--quiet"}, "", "no progress and no \"wrote\" lines; warnings and errors still show"},
          {{"-v", "--verbose"}, "", "print what each node decided (e.g. effects skipped as nil)"}},
         {}},
        {"validate", "SCENE",
         "check every frame's inputs and outputs without rendering",
         {kFrames, kMissingFrames, kSet, kVar},
         {"Beyond parsing the scene: every frame's graph is built and every node's image described, as a "
          "render does before computing any pixel, so that missing input files and frames, missing channels, "
          "images a Write's format cannot hold and output folders that cannot be written are reported."}},
        {"graph", "SCENE", "the scene's graph as Graphviz dot, on stdout",
         {kFrames, kMissingFrames, kSet, kVar},
         {"Each node shows its id, type and the files it reads or writes; each edge the input it feeds. "
          "`filmcomp graph s.yaml | dot -Tsvg > s.svg` draws it."}},
        {"nodes", "[TYPE...]", "the node types with their parameters, defaults and ranges",
         {{{"--names"}, "", "only the types' names, one a line"}},
         {"Every type, or those named (as scenes spell them: Defocus, Write), with each parameter's kind, "
          "default, choices or range, and what it does."}},
        {"farm submit", "SCENE", "render a shot on a Slurm cluster, as one array job",
         {kFrames,
          {{"--chunk"}, "N", "frames per array task, in the order written (default 10)"},
          {{"--max-parallel"}, "N", "at most N tasks running at once"},
          {{"--partition"}, "P", "Slurm partition (default: the cluster's default one)"},
          {{"--log-dir"}, "DIR",
           "where task logs (NAME_JOBID_TASK.log) and the batch script go (default: filmcomp-farm/ beside "
           "the scene file; compute nodes must see it)"},
          {{"--wait"}, "", "wait for the job to end; exit 1 if any task failed, naming its log"},
          kMissingFrames, kSet, kVar, kThreads, kTileSize},
         {"--missing-frames, --set, --var, --threads and --tile-size are passed on to every task's render. Each "
          "task runs `filmcomp render SCENE --frames CHUNK --skip-existing --progress lines`, so submitting "
          "again renders only the frames whose outputs are missing. Prints the job id. scripts/slurm_local.sh "
          "starts a one-machine cluster."}},
        {"farm status", "JOBID", "each task of a farm job: its frames, state and log", {}, {}},
        {"help", "[COMMAND]", "this overview, or a command's usage", {}, {}},
        {"version", "", "the version (also filmcomp --version)", {}, {}},
    };
    return all;
}

const Option kHelp{{"-h", "--help"}, "", "this usage"};

// `pieces` joined by spaces into lines of at most kWidth columns (a piece longer than a line
// has its own): the first line continues text `used` columns wide, the others are indented by
// `indent` spaces.
std::string wrap(const std::vector<std::string>& pieces, size_t used, size_t indent) {
    std::string out;
    size_t column = used;
    bool lineStart = true;
    for (const std::string& piece : pieces) {
        if (!lineStart && column + 1 + piece.size() > kWidth) {
            out += "\n" + std::string(indent, ' ');
            column = indent;
            lineStart = true;
        }
        if (!lineStart) {
            out += ' ';
            ++column;
        }
        out += piece;
        column += piece.size();
        lineStart = false;
    }
    return out;
}

std::vector<std::string> words(const std::string& text) {
    std::vector<std::string> all;
    std::istringstream in(text);
    for (std::string word; in >> word;) all.push_back(word);
    return all;
}

std::string synopsis(const Command& c) {
    return "filmcomp " + c.name + (c.operands.empty() ? "" : " " + c.operands);
}

// "  -q, --quiet           description...", wrapped.
std::string optionLines(const Option& o) {
    std::string spec = "  ";
    for (const std::string& name : o.names) spec += name + (&name == &o.names.back() ? "" : ", ");
    if (!o.value.empty()) spec += " " + o.value;
    // Two spaces at least between the option and its description: the completion script splits
    // there. A longer option has its description on the next line.
    const std::string gap = spec.size() + 2 > kHelpColumn ? "\n" + std::string(kHelpColumn, ' ')
                                                          : std::string(kHelpColumn - spec.size(), ' ');
    return spec + gap + wrap(words(o.help), kHelpColumn, kHelpColumn);
}

std::string usage(const Command& c) {
    const std::string start = "usage: " + synopsis(c);
    std::vector<std::string> items;
    for (const Option& o : c.options)
        items.push_back("[" + o.name() + (o.value.empty() ? "" : " " + o.value) + (o.repeats ? " ...]" : "]"));
    std::string text = start + (items.empty() ? "" : " " + wrap(items, start.size() + 1, start.size() + 1)) + "\n\n";
    // The summary as a sentence.
    text += char(std::toupper(static_cast<unsigned char>(c.summary[0]))) + c.summary.substr(1) + ".\n\noptions:\n";
    for (const Option& o : c.options) text += optionLines(o) + "\n";
    text += optionLines(kHelp) + "\n";
    for (const std::string& note : c.notes) text += "\n" + wrap(words(note), 0, 0) + "\n";
    return text + "\n" + kExitStatus + "\n";
}

}  // namespace

const Command* findCommand(const std::string& name) {
    for (const Command& c : commands())
        if (c.name == name) return &c;
    return nullptr;
}

const Option& optionOf(const Command& command, const std::string& flag) {
    for (const Option& o : command.options)
        if (std::find(o.names.begin(), o.names.end(), flag) != o.names.end()) return o;
    throw UsageError("unknown option '" + flag + "'");
}

bool isHelpFlag(const std::string& arg) { return arg == "-h" || arg == "--help"; }

std::optional<std::string> usageOf(const std::string& topic) {
    if (const Command* c = findCommand(topic)) return usage(*c);
    std::string group;
    for (const Command& c : commands())
        if (c.name.rfind(topic + " ", 0) == 0) group += (group.empty() ? "" : "\n") + usage(c);
    if (group.empty()) return std::nullopt;
    return group;
}

std::string overview() {
    std::vector<std::string> lines;
    for (const Command& c : commands()) lines.push_back(synopsis(c) + (c.options.empty() ? "" : " [options]"));
    size_t column = 0;
    for (const std::string& line : lines) column = std::max(column, line.size());
    std::string text = std::string("filmcomp ") + version() + " - photographic depth-of-field compositor\n\nusage:\n";
    for (size_t i = 0; i < lines.size(); ++i) {
        const std::string start = "  " + lines[i] + std::string(column + 2 - lines[i].size(), ' ');
        text += start + wrap(words(commands()[i].summary), start.size(), start.size()) + "\n";
    }
    return text + "\n`filmcomp COMMAND --help` (or `filmcomp help COMMAND`) shows a command's options.\n" + kExitStatus +
           "\n";
}

}  // namespace filmcomp::cli
