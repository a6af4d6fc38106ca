#include <filmcomp/scene.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace filmcomp {

namespace {

SourceLocation locate(const std::string& file, const YAML::Mark& mark) {
    if (mark.is_null()) return {file, 0, 0};
    return {file, mark.line + 1, mark.column + 1};
}

// YAML tree -> Value, keeping every value's position. Duplicate keys are rejected here because
// yaml-cpp silently keeps one of them.
Value toValue(const YAML::Node& node, const std::string& file) {
    Value v;
    switch (node.Type()) {
        case YAML::NodeType::Null:
        case YAML::NodeType::Undefined:
            break;
        case YAML::NodeType::Scalar:
            // Quoted scalars are strings for sure; plain ones may be numbers or booleans.
            v = node.Tag() == "!" ? Value(node.Scalar()) : Value::scalar(node.Scalar());
            break;
        case YAML::NodeType::Sequence: {
            Value::List list;
            for (const auto& item : node) list.push_back(toValue(item, file));
            v = Value(std::move(list));
            break;
        }
        case YAML::NodeType::Map: {
            Value::Map map;
            std::set<std::string> seen;
            for (const auto& kv : node) {
                if (!kv.first.IsScalar())
                    throw Error("map keys must be plain names", locate(file, kv.first.Mark()));
                const std::string key = kv.first.Scalar();
                if (!seen.insert(key).second)
                    throw Error("duplicate key '" + key + "'", locate(file, kv.first.Mark()));
                Value item = toValue(kv.second, file);
                if (item.where.line == 0) item.where = locate(file, kv.first.Mark());
                map.emplace_back(key, std::move(item));
            }
            v = Value::map(std::move(map));
            break;
        }
    }
    v.where = locate(file, node.Mark());
    return v;
}

const Value& required(const Value& map, const std::string& key, const std::string& what) {
    const Value* v = map.find(key);
    if (!v) throw Error("missing '" + key + "' " + what, map.where);
    return *v;
}

void rejectUnknownKeys(const Value& map, const std::set<std::string>& known, const std::string& where) {
    for (const auto& [key, value] : map.asMap())
        if (!known.count(key)) {
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            throw Error("unknown key '" + key + "' in " + where + " (accepted: " + list + ")", value.where);
        }
}

SceneSettings readSettings(const Value* settings) {
    SceneSettings s;
    if (!settings || settings->isNull()) return s;
    settings->asMap();
    rejectUnknownKeys(*settings, {"tile_size", "threads", "cache_mb", "camera"}, "settings");
    if (const Value* v = settings->find("tile_size")) {
        s.tileSize = v->asInt();
        if (s.tileSize < 8 || s.tileSize > 4096)
            throw Error("tile_size must be between 8 and 4096, got " + v->canonical(), v->where);
    }
    if (const Value* v = settings->find("threads")) {
        s.threads = v->asInt();
        if (s.threads < 0 || s.threads > 1024)
            throw Error("threads must be 0 (all cores) to 1024, got " + v->canonical(), v->where);
    }
    if (const Value* v = settings->find("cache_mb")) {
        s.cacheMegabytes = v->asFiniteNumber();
        if (s.cacheMegabytes < 0) throw Error("cache_mb must not be negative", v->where);
    }
    if (const Value* v = settings->find("camera")) {
        if (!v->isMap()) throw Error("'camera': expected a map of camera settings, got " + v->describe(), v->where);
        s.camera = *v;
    }
    return s;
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

void applyOverrides(std::vector<NodeDecl>& decls, const std::vector<ParamOverride>& overrides) {
    for (const ParamOverride& o : overrides) {
        auto decl = std::find_if(decls.begin(), decls.end(), [&](const NodeDecl& d) { return d.id == o.nodeId; });
        if (decl == decls.end()) throw Error("--set " + o.nodeId + "." + o.key + ": no node '" + o.nodeId + "'");
        if (o.key == "id" || o.key == "type")
            throw Error("--set " + o.nodeId + "." + o.key + ": a node's id and type cannot be overridden");
        Value value;
        try {
            value = toValue(YAML::Load(o.valueText), "--set " + o.nodeId + "." + o.key);
        } catch (const YAML::Exception& e) {
            throw Error("--set " + o.nodeId + "." + o.key + ": cannot parse '" + o.valueText + "': " + e.msg);
        }
        value.where = {"--set " + o.nodeId + "." + o.key, 0, 0};
        // "curve.gamma" reaches into the map held by "curve".
        std::vector<std::string> path;
        std::istringstream keys(o.key);
        for (std::string k; std::getline(keys, k, '.');) path.push_back(k);
        setPath(decl->params, path, 0, std::move(value));
    }
}

}  // namespace

ParamOverride parseOverride(const std::string& text) {
    const size_t eq = text.find('=');
    const size_t dot = text.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
        throw Error("--set expects ID.KEY=VALUE, got '" + text + "'");
    return {text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
}

Scene parseScene(const std::string& yamlText, const std::string& displayName, const std::string& baseDir,
                 const std::vector<ParamOverride>& overrides) {
    Value root;
    try {
        root = toValue(YAML::Load(yamlText), displayName);
    } catch (const YAML::Exception& e) {
        throw Error("YAML syntax error: " + e.msg, locate(displayName, e.mark));
    }
    if (!root.isMap()) throw Error("a scene file is a map with 'filmcomp', 'settings' and 'nodes'", root.where);
    rejectUnknownKeys(root, {"filmcomp", "settings", "nodes"}, "the scene");
    const Value& version = required(root, "filmcomp", "(the format version, e.g. 'filmcomp: 1')");
    if (!version.isNumber() || version.asNumber() != 1)
        throw Error("unsupported scene format version " + version.canonical() + " (this filmcomp reads version 1)",
                    version.where);

    Scene scene;
    scene.path = displayName;
    scene.settings = readSettings(root.find("settings"));

    const Value& nodes = required(root, "nodes", "(the list of nodes)");
    std::vector<NodeDecl> decls;
    if (!nodes.isList()) throw Error("'nodes': expected a list of nodes, got " + nodes.describe(), nodes.where);
    for (const Value& item : nodes.asList()) {
        if (!item.isMap()) throw Error("each node is a map with 'id' and 'type'", item.where);
        NodeDecl decl;
        decl.where = item.where;
        decl.baseDir = baseDir;
        const Value& id = required(item, "id", "for this node");
        const Value& type = required(item, "type", "for this node");
        if (!id.isString()) throw Error("'id': expected a string, got " + id.describe(), id.where);
        if (!type.isString()) throw Error("'type': expected a node type name, got " + type.describe(), type.where);
        decl.id = id.asString();
        if (decl.id.empty()) throw Error("empty node id", id.where);
        decl.type = type.asString();
        for (const auto& [key, value] : item.asMap())
            if (key != "id" && key != "type") decl.params.emplace_back(key, value);
        decls.push_back(std::move(decl));
    }
    applyOverrides(decls, overrides);
    scene.graph = Graph::build(std::move(decls));
    return scene;
}

Scene loadScene(const std::string& path, const std::vector<ParamOverride>& overrides) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error("'" + path + "' is a directory, not a scene file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open scene file '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    const std::string baseDir = std::filesystem::path(path).parent_path().string();
    return parseScene(text.str(), path, baseDir, overrides);
}

}  // namespace filmcomp
