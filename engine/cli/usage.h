#pragma once
// Every command's usage, written once: the parsers accept a command's options only as listed
// here, `filmcomp COMMAND --help` prints them, and `filmcomp --help` is built from each
// command's one-line summary. scripts/filmcomp-completion.bash reads the printed usage, so its
// layout is kept stable: an option's line starts with two spaces and the option, its value (a
// placeholder such as FILE, or choices a|b|c) after it, then two spaces and its description.
#include <optional>
#include <string>
#include <vector>

namespace filmcomp::cli {

struct Option {
    std::vector<std::string> names;  // its spellings, the long one last: {"-q", "--quiet"}
    std::string value;               // the argument it takes (N, FILE, bar|lines|none); "" for a flag
    std::string help;
    bool repeats = false;            // may be given more than once (--set A --set B)

    const std::string& name() const { return names.back(); }
};

struct Command {
    std::string name;      // "render", "farm submit"
    std::string operands;  // what follows the name besides options: "SCENE", "[TYPE...]"
    std::string summary;   // one line, for the overview and under the usage line
    std::vector<Option> options;     // -h, --help aside, which every command takes
    std::vector<std::string> notes;  // paragraphs after the options
};

// The command named `name` ("render", "farm submit"); nullptr when there is none.
const Command* findCommand(const std::string& name);

// What `flag` is among `command`'s options; throws UsageError when the command takes no such
// option.
const Option& optionOf(const Command& command, const std::string& flag);

bool isHelpFlag(const std::string& arg);  // -h or --help

// The full usage of `topic`: a command ("render", "farm submit"), or a group of commands
// ("farm": each of its commands' usage); nullopt when there is no such topic.
std::optional<std::string> usageOf(const std::string& topic);

// `filmcomp --help`: every command's synopsis and summary.
std::string overview();

}  // namespace filmcomp::cli
