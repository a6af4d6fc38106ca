#include <filmcomp/node.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace filmcomp {

const Value* NodeParams::find(const std::string& name) const {
    for (const auto& [key, value] : decl_.params)
        if (key == name) return &value;
    return nullptr;
}

SourceLocation NodeParams::where(const std::string& name) const {
    const Value* v = find(name);
    return v && v->where.known() ? v->where : decl_.where;
}

void NodeParams::fail(const std::string& name, const std::string& message) const {
    throw Error("'" + name + "': " + message, where(name), decl_.id);
}

namespace {
// Runs a typed read and re-labels its error with the parameter and node.
template <class Read>
auto readParam(const NodeParams& params, const std::string& name, Read read) {
    try {
        return read();
    } catch (const Error& e) {
        params.fail(name, e.message());
    }
}
}  // namespace

double NodeParams::number(const std::string& name, double fallback) const {
    const Value* v = find(name);
    return v ? readParam(*this, name, [&] { return v->asFiniteNumber(); }) : fallback;
}

int NodeParams::integer(const std::string& name, int fallback) const {
    const Value* v = find(name);
    return v ? readParam(*this, name, [&] { return v->asInt(); }) : fallback;
}

bool NodeParams::boolean(const std::string& name, bool fallback) const {
    const Value* v = find(name);
    return v ? readParam(*this, name, [&] { return v->asBool(); }) : fallback;
}

std::string NodeParams::string(const std::string& name, const std::string& fallback) const {
    const Value* v = find(name);
    if (!v) return fallback;
    if (v->isNumber()) return v->canonical();  // e.g. `bits: 16`
    return readParam(*this, name, [&] { return v->asString(); });
}

std::string NodeParams::choice(const std::string& name, const std::vector<std::string>& choices,
                               const std::string& fallback) const {
    std::string s = string(name, fallback);
    if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
        fail(name, "'" + s + "' is not one of: " + list);
    }
    return s;
}

std::vector<double> NodeParams::numbers(const std::string& name, std::vector<double> fallback) const {
    const Value* v = find(name);
    if (!v) return fallback;
    return readParam(*this, name, [&] {
        std::vector<double> out = v->asNumbers();
        for (double d : out)
            if (!std::isfinite(d)) throw Error("expected finite numbers");
        return out;
    });
}

std::string NodeParams::path(const std::string& name) const {
    std::string file = string(name, "");
    if (file.empty()) fail(name, "a file path is required");
    // The operating system would end the path at the NUL: "safe.exr\0/../../x.exr" is not
    // the file it looks like.
    if (file.find('\0') != std::string::npos) fail(name, "the path contains a NUL byte");
    std::filesystem::path p(file);
    if (p.is_relative() && !decl_.baseDir.empty()) p = std::filesystem::path(decl_.baseDir) / p;
    return p.lexically_normal().string();
}

void NodeRegistry::add(NodeType type) {
    auto same = [&](const NodeType& t) { return t.name == type.name; };
    types_.erase(std::remove_if(types_.begin(), types_.end(), same), types_.end());
    types_.push_back(std::move(type));
}

const NodeType* NodeRegistry::find(const std::string& name) const {
    for (const NodeType& t : types_)
        if (t.name == name) return &t;
    return nullptr;
}

}  // namespace filmcomp
