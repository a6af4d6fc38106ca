#include <filmcomp/node.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace filmcomp {

namespace {
ParamSpec make(std::string name, ParamKind kind, Value byDefault, std::string doc) {
    ParamSpec spec;
    spec.name = std::move(name);
    spec.kind = kind;
    spec.byDefault = std::move(byDefault);
    spec.doc = std::move(doc);
    return spec;
}
}  // namespace

ParamSpec ParamSpec::input(std::string name, std::string doc) {
    return optionalInput(std::move(name), std::move(doc)).require();
}
ParamSpec ParamSpec::optionalInput(std::string name, std::string doc) {
    return make(std::move(name), ParamKind::Input, {}, std::move(doc));
}
ParamSpec ParamSpec::number(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::Number, std::move(byDefault), std::move(doc));
}
ParamSpec ParamSpec::integer(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::Integer, std::move(byDefault), std::move(doc));
}
ParamSpec ParamSpec::boolean(std::string name, bool byDefault, std::string doc) {
    return make(std::move(name), ParamKind::Bool, byDefault, std::move(doc));
}
ParamSpec ParamSpec::string(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::String, std::move(byDefault), std::move(doc));
}
ParamSpec ParamSpec::choice(std::string name, std::vector<std::string> choices, std::string byDefault,
                            std::string doc) {
    ParamSpec spec = make(std::move(name), ParamKind::Enum, std::move(byDefault), std::move(doc));
    spec.choices = std::move(choices);
    return spec;
}
ParamSpec ParamSpec::list(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::List, std::move(byDefault), std::move(doc));
}
ParamSpec ParamSpec::map(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::Map, std::move(byDefault), std::move(doc));
}
ParamSpec ParamSpec::any(std::string name, Value byDefault, std::string doc) {
    return make(std::move(name), ParamKind::Any, std::move(byDefault), std::move(doc));
}

ParamSpec& ParamSpec::require() {
    required = true;
    return *this;
}

ParamSpec& ParamSpec::range(double least, double most, std::string unitName) {
    atLeast(least, std::move(unitName));
    max = most;
    return *this;
}

ParamSpec& ParamSpec::atLeast(double least, std::string unitName) {
    min = least;
    unit = std::move(unitName);
    return *this;
}

ParamSpec& ParamSpec::note(std::string text) {
    defaultNote = std::move(text);
    return *this;
}

std::string ParamSpec::rangeText() const {
    auto show = [&](double bound) { return Value(bound).str() + (unit.empty() ? "" : " " + unit); };
    if (min && max) return "from " + Value(*min).str() + " to " + show(*max);
    if (min) return "at least " + show(*min);
    if (max) return "at most " + show(*max);
    return "";
}

namespace {
const std::vector<ParamSpec> kNoSpecs;
}  // namespace

NodeParams::NodeParams(const NodeDecl& decl) : NodeParams(decl, kNoSpecs) {}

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

const ParamSpec& NodeParams::spec(const std::string& name) const {
    for (const ParamSpec& s : specs_)
        if (s.name == name) return s;
    throw std::logic_error("internal error: node type " + decl_.type + " reads parameter '" + name +
                           "', which it does not declare");
}

const Value& NodeParams::value(const std::string& name) const {
    const ParamSpec& s = spec(name);
    const Value* v = find(name);
    return v ? *v : s.byDefault;
}

const Value* NodeParams::mapKey(const std::string& name, const std::string& key) const {
    const Value* v = value(name).find(key);
    return v ? v : spec(name).byDefault.find(key);
}

const Value& NodeParams::given(const std::string& name) const {
    const Value& v = value(name);
    if (v.isNull())
        throw std::logic_error("internal error: node type " + decl_.type + " reads parameter '" + name +
                               "', which has no default, without checking that it was given");
    return v;
}

double NodeParams::inRange(const std::string& name, double d) const {
    const ParamSpec& s = spec(name);
    if ((s.min && d < *s.min) || (s.max && d > *s.max))
        fail(name, "must be " + s.rangeText() + ", got " + Value(d).str());
    return d;
}

double NodeParams::number(const std::string& name) const {
    const Value& v = given(name);
    return inRange(name, at(name, [&] { return v.asFiniteNumber(); }));
}

int NodeParams::integer(const std::string& name) const {
    const Value& v = given(name);
    return int(inRange(name, at(name, [&] { return v.asInt(); })));
}

bool NodeParams::boolean(const std::string& name) const {
    const Value& v = given(name);
    return at(name, [&] { return v.asBool(); });
}

std::string NodeParams::text(const std::string& name, const Value& v) const {
    if (v.isNumber()) return v.canonical();  // e.g. `bits: 16`
    return at(name, [&] { return v.asString(); });
}

std::string NodeParams::string(const std::string& name) const { return text(name, given(name)); }

std::vector<double> NodeParams::numbers(const std::string& name) const {
    const Value& v = given(name);
    return at(name, [&] {
        std::vector<double> out = v.asNumbers();
        for (double d : out)
            if (!std::isfinite(d)) throw Error("expected finite numbers");
        return out;
    });
}

std::string NodeParams::pathPattern(const std::string& name) const {
    const Value* v = find(name);
    const std::string file = v ? text(name, *v) : "";
    if (file.empty()) fail(name, "a file path is required");
    // The operating system would end the path at the NUL: "safe.exr\0/../../x.exr" is not
    // the file it looks like.
    if (file.find('\0') != std::string::npos) fail(name, "the path contains a NUL byte");
    std::filesystem::path p(file);
    if (p.is_relative() && !decl_.baseDir.empty() && !v->where.commandLine) p = std::filesystem::path(decl_.baseDir) / p;
    return p.lexically_normal().string();
}

std::string NodeParams::path(const std::string& name) const {
    const std::string pattern = pathPattern(name);
    if (!hasFramePattern(pattern)) return pattern;
    if (!decl_.frame)
        fail(name, "'" + pattern + "' names a frame sequence, so the scene renders frames: give --frames or "
                   "settings.frames");
    return frameFile(pattern, *decl_.frame);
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
