#include <filmcomp/scene.h>

#include <filmcomp/animation.h>
#include <filmcomp/frames.h>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <fstream>
#include <set>
#include <sstream>

namespace filmcomp {

namespace {

SourceLocation locate(const std::string& file, const YAML::Mark& mark) {
    if (mark.is_null()) return {file, 0, 0};
    return {file, mark.line + 1, mark.column + 1};
}

// Limits that keep hostile text from exhausting memory or the stack. No scene comes near them:
// a shot's scene is kilobytes, a few levels deep.
constexpr std::uintmax_t kMaxSceneBytes = 16u << 20;
constexpr size_t kMaxValues = 1'000'000;
constexpr int kMaxNesting = 100;

// Builds Values straight from the parser's events rather than from YAML::Load's tree: so that an
// alias is expanded under a budget (a 700-byte "billion laughs" would otherwise expand to
// gigabytes), an alias carries its own position rather than its anchor's, nesting is bounded, and
// duplicate keys (which yaml-cpp silently merges) are caught where they are written.
class ValueBuilder final : public YAML::EventHandler {
public:
    ValueBuilder(std::string file, bool commandLine) : file_(std::move(file)), commandLine_(commandLine) {}

    const SourceLocation& start() const { return start_; }
    // The document's root, once a document has been handled; throws the first mistake found in it.
    Value take() {
        if (mistake_) throw *mistake_;
        return std::move(root_);
    }

    void OnDocumentStart(const YAML::Mark& mark) override { start_ = locate(file_, mark); }
    void OnDocumentEnd() override {}

    void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
        if (mistake_) return;
        Value v;
        v.where = locate(file_, mark);
        finish(std::move(v), 1, anchor, mark);
    }
    void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
        if (mistake_) return;
        auto it = anchors_.find(anchor);
        if (it == anchors_.end()) return note(Error("unknown YAML alias", locate(file_, mark)));
        if (expectingKey()) return note(Error("map keys must be plain names", locate(file_, mark)));
        // Checked before copying: the copy itself is what a "billion laughs" would blow up.
        checkBudget(it->second.second, mark);
        Value copy = it->second.first;
        copy.where = locate(file_, mark);
        finish(std::move(copy), it->second.second, YAML::NullAnchor, mark);
    }
    void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                  const std::string& text) override {
        if (mistake_) return;
        // Quoted scalars are strings for sure; plain ones may be numbers or booleans.
        Value v = tag == "!" ? Value(text) : Value::scalar(text);
        v.where = locate(file_, mark);
        finish(std::move(v), 1, anchor, mark, &text);
    }
    void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                         YAML::EmitterStyle::value) override {
        if (mistake_) return;
        if (mistake_) return;
        open(mark, anchor, false);
    }
    void OnSequenceEnd() override {
        if (!mistake_) close();
    }
    void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                    YAML::EmitterStyle::value) override {
        if (mistake_) return;
        open(mark, anchor, true);
    }
    void OnMapEnd() override {
        if (!mistake_) close();
    }

private:
    struct Open {
        bool isMap;
        YAML::Mark mark;
        SourceLocation where;
        YAML::anchor_t anchor;
        size_t count = 1;  // values inside, itself included, aliases expanded
        Value::List list;
        Value::Map map;
        std::set<std::string> keys;
        bool haveKey = false;  // a map's key was read; its value comes next
        std::string key;
        SourceLocation keyWhere;
    };

    // A mistake in the document's meaning is reported once the parser has read all of it, so
    // that a syntax error further on (an unclosed bracket) is what the user is told first. The
    // rest of the document is parsed but not built.
    void note(Error mistake) { mistake_ = std::move(mistake); }

    bool expectingKey() const { return !stack_.empty() && stack_.back().isMap && !stack_.back().haveKey; }

    void open(const YAML::Mark& mark, YAML::anchor_t anchor, bool isMap) {
        if (expectingKey()) return note(Error("map keys must be plain names", locate(file_, mark)));
        if (int(stack_.size()) >= kMaxNesting)
            return note(Error("the scene is nested deeper than " + std::to_string(kMaxNesting) + " levels",
                              locate(file_, mark)));
        Open o;
        o.isMap = isMap;
        o.mark = mark;
        o.where = locate(file_, mark);
        o.anchor = anchor;
        stack_.push_back(std::move(o));
        charge(1, mark);
    }

    void close() {
        Open o = std::move(stack_.back());
        stack_.pop_back();
        Value v = o.isMap ? Value::map(std::move(o.map)) : Value(std::move(o.list));
        v.where = o.where;
        // Already charged to the budget value by value while it was being built.
        total_ -= o.count;
        finish(std::move(v), o.count, o.anchor, o.mark);
    }

    void charge(size_t count, const YAML::Mark& mark) {
        checkBudget(count, mark);
        total_ += count;
    }

    void checkBudget(size_t more, const YAML::Mark& mark) const {
        if (total_ + more > kMaxValues)
            throw Error("the scene expands to more than " + std::to_string(kMaxValues) +
                            " values (YAML aliases repeat what they name)",
                        locate(file_, mark));
    }

    // A complete value: kept for later aliases, then added to what contains it.
    void finish(Value v, size_t count, YAML::anchor_t anchor, const YAML::Mark& mark,
                const std::string* scalarText = nullptr) {
        if (expectingKey()) {
            Open& map = stack_.back();
            if (!scalarText || !v.isString()) return note(Error("map keys must be plain names", v.where));
            if (!map.keys.insert(*scalarText).second)
                return note(Error("duplicate key '" + *scalarText + "'", v.where));
            map.haveKey = true;
            map.key = *scalarText;
            map.keyWhere = v.where;
            return;
        }
        charge(count, mark);
        if (anchor != YAML::NullAnchor) anchors_[anchor] = {v, count};
        if (stack_.empty()) {
            root_ = std::move(v);
            return;
        }
        Open& parent = stack_.back();
        parent.count += count;
        if (parent.isMap) {
            // An empty value (`key:`) has no position of its own worth showing: point at its key.
            if (v.isNull()) v.where = parent.keyWhere;
            parent.map.emplace_back(std::move(parent.key), std::move(v));
            parent.haveKey = false;
        } else {
            parent.list.push_back(std::move(v));
        }
    }

    SourceLocation locate(const std::string& file, const YAML::Mark& mark) const {
        SourceLocation where = filmcomp::locate(file, mark);
        where.commandLine = commandLine_;
        return where;
    }

    std::string file_;
    bool commandLine_;
    std::vector<Open> stack_;
    std::map<YAML::anchor_t, std::pair<Value, size_t>> anchors_;
    size_t total_ = 0;
    Value root_;
    std::optional<Error> mistake_;
    SourceLocation start_;
};

// The one YAML document of `text` as a Value (null for an empty text); positions in errors name
// `file`, and say whether it was given on the command line.
Value parseYaml(const std::string& text, const std::string& file, bool commandLine = false) {
    std::istringstream in(text);
    try {
        YAML::Parser parser(in);
        ValueBuilder builder(file, commandLine);
        if (!parser.HandleNextDocument(builder)) {
            Value empty;
            empty.where = {file, 0, 0};
            return empty;
        }
        Value root = builder.take();
        // A stream of documents is not a scene; silently using the first would hide the rest.
        ValueBuilder rest(file, commandLine);
        if (parser.HandleNextDocument(rest))
            throw Error("more than one YAML document (a scene file holds one; remove the '---' or '...' "
                        "that starts another)",
                        rest.start());
        return root;
    } catch (const YAML::DeepRecursion& e) {
        throw Error("the scene is nested deeper than " + std::to_string(kMaxNesting) + " levels",
                    locate(file, e.mark));
    } catch (const YAML::Exception& e) {
        throw Error("YAML syntax error: " + e.msg, locate(file, e.mark));
    }
}

const Value& required(const Value& map, const std::string& key, const std::string& what) {
    const Value* v = map.find(key);
    if (!v) throw Error("missing '" + key + "' " + what, map.where);
    return *v;
}

void rejectUnknownKeys(const Value& map, const std::set<std::string>& known, const std::string& where) {
    for (const auto& [key, value] : map.asMap())
        if (!known.count(key))
            throw Error("unknown key '" + key + "' in " + where + " (accepted: " +
                            listed(std::vector<std::string>(known.begin(), known.end())) + ")",
                        value.where);
}

SceneSettings readSettings(const Value& settings) {
    SceneSettings s;
    if (settings.isNull()) return s;
    settings.asMap();
    rejectUnknownKeys(settings,
                      {"tile_size", "threads", "cache_mb", "max_image_pixels", "camera", "frames", "missing_frames"},
                      "settings");
    if (const Value* v = settings.find("tile_size")) {
        s.tileSize = v->asInt();
        if (s.tileSize < 8 || s.tileSize > 4096)
            throw Error("tile_size must be between 8 and 4096, got " + v->canonical(), v->where);
    }
    if (const Value* v = settings.find("threads")) {
        s.threads = v->asInt();
        if (s.threads < 0 || s.threads > 1024)
            throw Error("threads must be 0 (all cores) to 1024, got " + v->canonical(), v->where);
    }
    if (const Value* v = settings.find("cache_mb")) {
        s.cacheMegabytes = v->asFiniteNumber();
        // Bounded so that the byte count cannot overflow (1e300 MiB once wrapped to 0).
        constexpr double kMaxCacheMegabytes = 1 << 24;
        if (!(s.cacheMegabytes >= 0 && s.cacheMegabytes <= kMaxCacheMegabytes))
            throw Error("cache_mb must be between 0 and " + std::to_string(int(kMaxCacheMegabytes)) +
                            " (16 TiB), got " + v->canonical(),
                        v->where);
    }
    if (const Value* v = settings.find("max_image_pixels")) {
        const double pixels = v->asFiniteNumber();
        // 2^40 pixels (a million by a million) is past any machine's memory: a typo, not a wish.
        if (!(pixels >= 1 && pixels <= double(int64_t(1) << 40) && pixels == std::floor(pixels)))
            throw Error("max_image_pixels must be a whole number from 1 to 2^40, got " + v->canonical(), v->where);
        s.maxImagePixels = int64_t(pixels);
    }
    if (const Value* v = settings.find("camera")) {
        if (!v->isMap()) throw Error("'camera': expected a map of camera settings, got " + v->describe(), v->where);
        checkCurves(*v);
        s.camera = *v;
    }
    if (const Value* v = settings.find("frames")) {
        // `frames: 1001` is one frame; a list is text: `frames: 1001-1100`.
        if (!v->isString() && !v->isNumber())
            throw Error("'frames': expected a frame list such as 1001-1100, got " + v->describe(), v->where);
        try {
            s.frames = parseFrames(v->isNumber() ? v->canonical() : v->asString());
        } catch (const Error& e) {
            throw Error("'frames': " + e.message(), v->where);
        }
    }
    if (const Value* v = settings.find("missing_frames")) {
        if (!v->isString()) throw Error("'missing_frames': expected error, black or hold, got " + v->describe(), v->where);
        try {
            s.missingFrames = parseMissingFrames(v->asString());
        } catch (const Error& e) {
            throw Error("'missing_frames': " + e.message(), v->where);
        }
    }
    return s;
}

// `text` with each ${NAME} replaced by its variable's value ($${ is a literal "${").
std::string expandVariables(const std::string& text, const SourceLocation& where,
                            const std::map<std::string, std::string>& variables) {
    std::string out;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text.compare(i, 3, "$${") == 0) {
            out += "${";
            i += 2;
            continue;
        }
        if (text.compare(i, 2, "${") != 0) {
            out += text[i];
            continue;
        }
        const size_t end = text.find('}', i + 2);
        if (end == std::string::npos) throw Error("'${' without its closing '}' in '" + text + "'", where);
        const std::string name = text.substr(i + 2, end - i - 2);
        if (name.empty() || name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") !=
                                std::string::npos)
            throw Error("'${" + name + "}' is not a variable name (letters, digits and '_')", where);
        auto given = variables.find(name);
        const char* environment = std::getenv(name.c_str());
        if (given != variables.end()) out += given->second;
        else if (environment) out += environment;
        else throw Error("undefined variable ${" + name + "} (set it in the environment or with --var " + name + "=VALUE)", where);
        i = end;
    }
    return out;
}

Value expandVariables(const Value& v, const std::map<std::string, std::string>& variables) {
    return v.withStrings([&](const std::string& text, const SourceLocation& where) {
        return expandVariables(text, where, variables);
    });
}

// Replaces (or adds) map[path[i]]...[path.back()] with `value`; a missing or non-map level
// becomes a map.
void setPath(Value::Map& map, const std::vector<std::string>& path, size_t i, Value value) {
    auto entry = std::find_if(map.begin(), map.end(), [&](const auto& kv) { return kv.first == path[i]; });
    if (entry == map.end()) entry = map.insert(map.end(), {path[i], Value()});
    if (i + 1 == path.size()) {
        entry->second = std::move(value);
        return;
    }
    Value::Map inner = entry->second.isMap() ? entry->second.asMap() : Value::Map{};
    setPath(inner, path, i + 1, std::move(value));
    const SourceLocation where = entry->second.where;
    entry->second = Value::map(std::move(inner));
    entry->second.where = where;
}

// `--set settings.KEY=VALUE` sets the scene's settings, not a node's parameters.
const char* const kSettingsId = "settings";

// Puts the value of `--set ID.KEY=VALUE` at KEY of `map` ("curve.gamma" reaches into the map held
// by "curve").
void applyOverride(Value::Map& map, const ParamOverride& o, const std::map<std::string, std::string>& variables) {
    // Errors caused by the value name the argument that gave it, not a place in the scene:
    // "--set ID.KEY=VALUE" for the value itself (shortened: it may be long), "--set ID.KEY"
    // with the column for anything inside it.
    const std::string origin = "--set " + o.nodeId + "." + o.key;
    constexpr size_t kShownValue = 40;
    const std::string shown =
        o.valueText.size() <= kShownValue ? o.valueText : o.valueText.substr(0, kShownValue) + "...";
    Value value = expandVariables(parseYaml(o.valueText, origin, true), variables);
    value.where = {origin + "=" + shown, 0, 0, true};
    std::vector<std::string> path;
    std::istringstream keys(o.key);
    for (std::string k; std::getline(keys, k, '.');) path.push_back(k);
    setPath(map, path, 0, std::move(value));
}

void applyOverrides(std::vector<NodeDecl>& decls, const std::vector<ParamOverride>& overrides,
                    const std::map<std::string, std::string>& variables) {
    for (const ParamOverride& o : overrides) {
        auto decl = std::find_if(decls.begin(), decls.end(), [&](const NodeDecl& d) { return d.id == o.nodeId; });
        if (o.nodeId == kSettingsId) {
            if (decl != decls.end())
                throw Error("--set " + o.nodeId + "." + o.key + ": '" + o.nodeId +
                            "' names the scene's settings, and also a node (rename the node to --set it)");
            continue;  // applied by settingsOf()
        }
        if (decl == decls.end()) throw Error("--set " + o.nodeId + "." + o.key + ": no node '" + o.nodeId + "'");
        if (o.key == "id" || o.key == "type")
            throw Error("--set " + o.nodeId + "." + o.key + ": a node's id and type cannot be overridden");
        applyOverride(decl->params, o, variables);
    }
}

// The scene's settings with each `--set settings.KEY=VALUE` put in, so that they are read and
// checked as if the file gave them.
Value settingsOf(const Value& root, const LoadOptions& options) {
    const Value* given = root.find(kSettingsId);
    Value settings = given ? *given : Value();
    for (const ParamOverride& o : options.overrides) {
        if (o.nodeId != kSettingsId) continue;
        // asMap() of settings that are no map is the file's error, at its settings.
        Value::Map map = settings.isNull() ? Value::Map{} : settings.asMap();
        applyOverride(map, o, options.variables);
        const SourceLocation where = settings.where;
        settings = Value::map(std::move(map));
        settings.where = where;
    }
    return settings;
}

}  // namespace

ParamOverride parseOverride(const std::string& text) {
    const size_t eq = text.find('=');
    const size_t dot = text.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
        throw Error("--set expects ID.KEY=VALUE, got '" + text + "'");
    return {text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
}

std::pair<std::string, std::string> parseVariable(const std::string& text) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--var expects NAME=VALUE, got '" + text + "'");
    return {text.substr(0, eq), text.substr(eq + 1)};
}

Scene parseScene(const std::string& yamlText, const std::string& displayName, const std::string& baseDir,
                 const LoadOptions& options) {
    const Value root = expandVariables(parseYaml(yamlText, displayName), options.variables);
    if (!root.isMap()) throw Error("a scene file is a map with 'filmcomp', 'settings' and 'nodes'", root.where);
    rejectUnknownKeys(root, {"filmcomp", "settings", "nodes"}, "the scene");
    const Value& version = required(root, "filmcomp", "(the format version, e.g. 'filmcomp: 1')");
    if (!version.isNumber() || version.asNumber() != 1)
        throw Error("unsupported scene format version " + version.canonical() + " (this filmcomp reads version 1)",
                    version.where);

    Scene scene;
    scene.path = displayName;
    const Value settings = settingsOf(root, options);
    scene.settings = readSettings(settings);
    if (options.frames) scene.settings.frames = *options.frames;
    if (options.missingFrames) scene.settings.missingFrames = *options.missingFrames;
    std::optional<int> frame;
    if (!scene.settings.frames.empty()) frame = scene.settings.frames.front();

    const Value& nodes = required(root, "nodes", "(the list of nodes)");
    std::vector<NodeDecl> decls;
    if (!nodes.isList()) throw Error("'nodes': expected a list of nodes, got " + nodes.describe(), nodes.where);
    for (const Value& item : nodes.asList()) {
        if (!item.isMap()) throw Error("each node is a map with 'id' and 'type'", item.where);
        NodeDecl decl;
        decl.where = item.where;
        decl.baseDir = baseDir;
        decl.frame = frame;
        decl.missingFrames = scene.settings.missingFrames;
        const Value& id = required(item, "id", "for this node");
        const Value& type = required(item, "type", "for this node");
        if (!id.isString()) throw Error("'id': expected a string, got " + id.describe(), id.where);
        if (!type.isString()) throw Error("'type': expected a node type name, got " + type.describe(), type.where);
        decl.id = id.asString();
        if (decl.id.empty()) throw Error("empty node id", id.where);
        // --set ID.KEY=VALUE splits at the first dot: an id with one could not be reached.
        if (decl.id.find('.') != std::string::npos)
            throw Error("node id '" + decl.id + "' must not contain '.' (--set ID.KEY=VALUE would split it)", id.where);
        decl.type = type.asString();
        for (const auto& [key, value] : item.asMap())
            if (key != "id" && key != "type") decl.params.emplace_back(key, value);
        decls.push_back(std::move(decl));
    }
    applyOverrides(decls, options.overrides, options.variables);
    scene.graph = Graph::build(std::move(decls));
    return scene;
}

Scene loadScene(const std::string& path, const LoadOptions& options) {
    // Checked before opening: opening a FIFO blocks until someone writes to it, and a device such
    // as /dev/zero never ends.
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw Error("cannot open scene file '" + path + "': no such file");
    if (std::filesystem::is_directory(status)) throw Error("'" + path + "' is a directory, not a scene file");
    if (!std::filesystem::is_regular_file(status))
        throw Error("'" + path + "' is not a regular file, so not a scene file");
    const Error tooLarge("scene file '" + path + "' is larger than " + std::to_string(kMaxSceneBytes >> 20) + " MiB");
    if (std::filesystem::file_size(path, ec) > kMaxSceneBytes) throw tooLarge;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open scene file '" + path + "': " + std::strerror(errno));
    // Read at most one byte past the limit: the file may have grown since it was measured.
    std::string text(size_t(kMaxSceneBytes) + 1, '\0');
    in.read(text.data(), std::streamsize(text.size()));
    text.resize(size_t(in.gcount()));
    if (text.size() > kMaxSceneBytes) throw tooLarge;
    const std::string baseDir = std::filesystem::path(path).parent_path().string();
    return parseScene(text, path, baseDir, options);
}

}  // namespace filmcomp
