#include <filmcomp/graph.h>

#include <filmcomp/animation.h>
#include <filmcomp/frames.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace filmcomp {

namespace {

uint64_t fnv1a(uint64_t hash, const std::string& text) {
    for (unsigned char c : text) {
        hash ^= c;
        hash *= 1099511628211ull;
    }
    return hash ^ 0xff;  // separator, so ("ab","c") and ("a","bc") differ
}

const ParamSpec* findSpec(const NodeType& type, const std::string& key) {
    for (const ParamSpec& p : type.params)
        if (p.name == key) return &p;
    return nullptr;
}

std::string knownKeys(const NodeType& type) {
    std::vector<std::string> keys{"id", "type"};
    for (const ParamSpec& p : type.params) keys.push_back(p.name);
    return listed(keys);
}

// The structural type check every declaration gets, from the type's ParamSpecs; ranges are
// checked as the node reads its parameters (NodeParams), meaning by the node itself.
void checkParamKind(const ParamSpec& spec, const Value& v) {
    auto bad = [&](const std::string& expected) {
        throw Error("'" + spec.name + "': expected " + expected + ", got " + v.describe(), v.where);
    };
    switch (spec.kind) {
        case ParamKind::Number:
            if (!v.isNumber()) bad("a number");
            break;
        case ParamKind::Integer:
            if (!v.isNumber()) bad("a whole number");
            try { v.asInt(); } catch (const Error& e) { bad("a whole number"); }
            break;
        case ParamKind::Bool:
            try { v.asBool(); } catch (const Error&) { bad("true or false"); }
            break;
        case ParamKind::String:
        case ParamKind::Input:
            if (!v.isString() || v.asString().empty()) bad(spec.kind == ParamKind::Input ? "a node id" : "a string");
            break;
        case ParamKind::Enum: {
            std::string s = v.isString() || v.isNumber() ? v.canonical() : "";
            if (v.isString()) s = v.asString();
            if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
                bad("one of " + listed(spec.choices));
            break;
        }
        case ParamKind::List:
            if (!v.isList()) bad("a list");
            break;
        case ParamKind::Map:
            if (!v.isMap()) bad("a map");
            break;
        case ParamKind::Any:
            break;
    }
}

// Where the edge "consumer reads source" was written: the value of the input parameter.
SourceLocation edgeLocation(const Graph::Entry& consumer, int source) {
    const std::vector<std::string> slots = consumer.node->inputSlots();
    for (size_t slot = 0; slot < consumer.inputs.size(); ++slot)
        if (consumer.inputs[slot] == source) return NodeParams(consumer.decl).where(slots[slot]);
    return consumer.decl.where;
}

// Refuses outputs that would collide: two nodes writing one file (the later would silently
// replace the earlier), or a node writing a file the graph reads (replaced while being read).
void checkFiles(const std::vector<Graph::Entry>& entries) {
    std::map<std::string, const Graph::Entry*> writers;
    for (const Graph::Entry& entry : entries)
        for (const std::string& file : entry.node->filesWritten()) {
            auto [it, added] = writers.emplace(fileIdentity(file), &entry);
            if (!added)
                throw Error("nodes '" + it->second->decl.id + "' and '" + entry.decl.id + "' both write '" + file + "'",
                            entry.decl.where, entry.decl.id);
        }
    for (const Graph::Entry& entry : entries)
        for (const std::string& file : entry.node->filesRead()) {
            auto it = writers.find(fileIdentity(file));
            if (it != writers.end())
                throw Error("writes '" + file + "', which node '" + entry.decl.id + "' reads", it->second->decl.where,
                            it->second->decl.id);
        }
}

}  // namespace

std::string fileIdentity(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(absolute, ec);
    return "path " + (ec ? absolute.lexically_normal() : canonical).string();
}

bool sameFile(const std::string& a, const std::string& b) { return fileIdentity(a) == fileIdentity(b); }

namespace {

// Whether a declared value names a frame-numbered file, wherever it sits: strings that are not
// paths rarely hold "####" or "%04d", and if one does the node is only rebuilt for each frame.
bool namesSequence(const Value& v) {
    if (v.isString()) return hasFramePattern(v.asString());
    if (v.isList())
        return std::any_of(v.asList().begin(), v.asList().end(), [](const Value& e) { return namesSequence(e); });
    if (v.isMap())
        return std::any_of(v.asMap().begin(), v.asMap().end(), [](const auto& kv) { return namesSequence(kv.second); });
    return false;
}

// Text parameters keep the word `frame`: a file or a colour space may be called that.
bool holdsText(const ParamSpec& spec) {
    return spec.kind == ParamKind::String || spec.kind == ParamKind::Enum || spec.kind == ParamKind::Input;
}

}  // namespace

// Builds entry `index` from its declaration at `frame`: keyframed values resolved, then checked
// and read by the node type like any other.
void Graph::makeNode(size_t index, std::optional<int> frame) {
    NodeDecl decl = declared_[index];
    decl.frame = frame;
    const NodeType* type = registry_->find(decl.type);
    for (auto& [key, value] : decl.params) {
        const ParamSpec& spec = *findSpec(*type, key);
        if (holdsText(spec) || !isAnimated(value)) continue;
        if (!frame)
            throw Error("'" + key + "' is keyframed, so the scene renders frames: give --frames or settings.frames",
                        value.where, decl.id);
        const SourceLocation where = value.where;
        value = filmcomp::atFrame(value, *frame);
        // Between keys a whole-number parameter takes the nearest whole number, as Nuke's
        // integer knobs do.
        if (spec.kind == ParamKind::Integer && value.isNumber()) {
            value = Value(std::round(value.asNumber()));
            value.where = where;
        }
    }
    for (const auto& [key, value] : decl.params) {
        try {
            checkParamKind(*findSpec(*type, key), value);
        } catch (const Error& e) {
            throw e.withContext(decl.id, decl.where);
        }
    }
    const NodeParams params(decl, type->params);
    for (const ParamSpec& spec : type->params)
        if (spec.required && !params.has(spec.name))
            throw Error("missing required key '" + spec.name + "' for " + decl.type, decl.where, decl.id);
    Entry& entry = entries_[index];
    try {
        entry.node = type->create(params);
    } catch (const Error& e) {
        throw e.withContext(decl.id, decl.where);
    } catch (const std::exception& e) {
        throw Error(e.what(), decl.where, decl.id);
    }
    entry.decl = std::move(decl);
}

std::shared_ptr<const Graph> Graph::build(std::vector<NodeDecl> decls, const NodeRegistry& registry) {
    std::shared_ptr<Graph> graph(new Graph());
    std::unordered_map<std::string, int>& indexOf = graph->index_;
    graph->registry_ = &registry;

    for (NodeDecl& decl : decls) {
        if (decl.id.empty()) throw Error("node without an 'id'", decl.where);
        if (indexOf.count(decl.id))
            throw Error("duplicate node id '" + decl.id + "' (first declared at " +
                            graph->declared_[size_t(indexOf[decl.id])].where.str() + ")",
                        decl.where);
        const NodeType* type = registry.find(decl.type);
        if (!type) throw Error("unknown node type '" + decl.type + "' (see `filmcomp nodes`)", decl.where, decl.id);
        bool animated = false, sequence = false;
        for (const auto& [key, value] : decl.params) {
            const ParamSpec* spec = findSpec(*type, key);
            if (!spec)
                throw Error("unknown key '" + key + "' for " + decl.type + " (accepted: " + knownKeys(*type) + ")",
                            value.where.known() ? value.where : decl.where, decl.id);
            try {
                checkCurves(value);
            } catch (const Error& e) {
                throw e.withContext(decl.id, decl.where);
            }
            animated = animated || (!holdsText(*spec) && isAnimated(value));
            // Node ids and choices are never file names.
            sequence = sequence || (spec->kind != ParamKind::Input && spec->kind != ParamKind::Enum && namesSequence(value));
        }
        // One frame for the whole graph: atFrame() moves all of it.
        if (decl.frame) graph->frame_ = decl.frame;
        graph->frameDependent_.push_back(animated || sequence);
        graph->namesSequence_.push_back(sequence);
        indexOf[decl.id] = int(graph->declared_.size());
        graph->declared_.push_back(std::move(decl));
    }
    graph->entries_.resize(graph->declared_.size());
    for (size_t i = 0; i < graph->declared_.size(); ++i) graph->makeNode(i, graph->declared_[i].frame);

    // Connections: every input slot names an existing node (or is optional and absent).
    for (Entry& entry : graph->entries_) {
        const std::vector<std::string> slots = entry.node->inputSlots();
        NodeParams params(entry.decl);
        for (size_t slot = 0; slot < slots.size(); ++slot) {
            const Value* ref = params.find(slots[slot]);
            if (!ref) {
                if (!entry.node->inputOptional(slot))
                    throw Error("missing input '" + slots[slot] + "'", entry.decl.where, entry.decl.id);
                entry.inputs.push_back(-1);
                continue;
            }
            const std::string& source = ref->asString();
            auto it = indexOf.find(source);
            if (it == indexOf.end())
                throw Error("input '" + slots[slot] + "' names unknown node '" + source + "'",
                            params.where(slots[slot]), entry.decl.id);
            if (graph->entries_[it->second].node->isOutput())
                throw Error("input '" + slots[slot] + "' names '" + source + "', a " +
                                graph->entries_[it->second].decl.type + " node, which has no image output",
                            params.where(slots[slot]), entry.decl.id);
            entry.inputs.push_back(it->second);
        }
    }

    // Kahn's algorithm: a topological order, or the nodes left over form (or hang off) a cycle.
    const size_t n = graph->entries_.size();
    std::vector<int> pending(n, 0);
    std::vector<std::vector<int>> consumers(n);
    for (size_t i = 0; i < n; ++i)
        for (int src : graph->entries_[i].inputs)
            if (src >= 0) {
                ++pending[i];
                consumers[size_t(src)].push_back(int(i));
            }
    std::vector<int> ready;
    for (size_t i = 0; i < n; ++i)
        if (pending[i] == 0) ready.push_back(int(i));
    for (size_t k = 0; k < ready.size(); ++k)
        for (int c : consumers[size_t(ready[k])])
            if (--pending[size_t(c)] == 0) ready.push_back(c);
    if (ready.size() != n) {
        // Walk inputs from a leftover node until one repeats: that loop is the cycle to report.
        int start = 0;
        while (pending[size_t(start)] == 0) ++start;
        std::vector<int> path{start};
        std::set<int> seen{start};
        for (;;) {
            int next = -1;
            for (int src : graph->entries_[size_t(path.back())].inputs)
                if (src >= 0 && pending[size_t(src)] > 0) { next = src; break; }
            if (seen.count(next)) {
                // The loop is next -> ... -> path.back() -> next. It is reported at an edge given
                // by an argument (--set) if there is one, since that is what the user just
                // changed, else at the node where the walk closed it.
                std::vector<int> loop{next};
                for (auto it = path.rbegin(); it != path.rend() && *it != next; ++it) loop.push_back(*it);
                std::string text = graph->entries_[size_t(next)].decl.id;
                for (size_t k = 1; k < loop.size(); ++k) text = graph->entries_[size_t(loop[k])].decl.id + " -> " + text;
                text = graph->entries_[size_t(next)].decl.id + " -> " + text;
                const Entry* blamed = &graph->entries_[size_t(next)];
                SourceLocation where = blamed->decl.where;
                for (size_t k = 0; k < loop.size(); ++k) {
                    const Entry& consumer = graph->entries_[size_t(loop[k])];
                    // loop[k] reads loop[k - 1], and loop[0] the last.
                    const int source = loop[(k + loop.size() - 1) % loop.size()];
                    const SourceLocation at = edgeLocation(consumer, source);
                    if (at.line == 0 && !at.file.empty()) {
                        blamed = &consumer;
                        where = at;
                        break;
                    }
                }
                throw Error("cycle in the graph: " + text, where, blamed->decl.id);
            }
            path.push_back(next);
            seen.insert(next);
        }
    }
    graph->order_ = ready;
    graph->finish();
    return graph;
}

void Graph::finish() {
    checkFiles(entries_);
    // Hashes in topological order: inputs are hashed by their own hash, not their id, so two
    // identically built branches share cache entries.
    for (int i : order_) {
        Entry& entry = entries_[size_t(i)];
        const std::vector<std::string> slots = entry.node->inputSlots();
        // baseDir: the same relative file name means another file in another scene folder.
        uint64_t h = fnv1a(fnv1a(14695981039346656037ull, entry.decl.type), entry.decl.baseDir);
        for (const auto& [key, value] : entry.decl.params)
            if (std::find(slots.begin(), slots.end(), key) == slots.end())
                h = fnv1a(fnv1a(h, key), value.canonical());
        // The same pattern is another file at every frame (keyframed values are hashed resolved,
        // so a node whose keys hold still shares its tiles from frame to frame).
        if (namesSequence_[size_t(i)] && entry.decl.frame) h = fnv1a(h, "frame " + std::to_string(*entry.decl.frame));
        for (int src : entry.inputs)
            h = fnv1a(h, src < 0 ? std::string("-") : std::to_string(entries_[size_t(src)].hash));
        entry.hash = h;
    }
}

bool Graph::animated() const {
    return std::find(frameDependent_.begin(), frameDependent_.end(), true) != frameDependent_.end();
}

std::shared_ptr<const Graph> Graph::atFrame(int frame) const {
    if (frame_ == frame || !animated()) return shared_from_this();
    std::shared_ptr<Graph> graph(new Graph(*this));
    graph->frame_ = frame;
    for (size_t i = 0; i < entries_.size(); ++i)
        if (frameDependent_[i]) graph->makeNode(i, frame);
    graph->finish();
    return graph;
}

std::shared_ptr<const Graph> Graph::rebuiltWith(const std::string& id,
                                               const std::function<void(NodeDecl&)>& change) const {
    const int index = find(id);
    if (index < 0) throw Error("no node '" + id + "' in the graph");
    std::vector<NodeDecl> decls = declared_;
    change(decls[size_t(index)]);
    std::shared_ptr<const Graph> graph = build(std::move(decls), *registry_);
    return frame_ ? graph->atFrame(*frame_) : graph;
}

std::shared_ptr<const Graph> Graph::withParams(const std::string& id, const Value::Map& params) const {
    return rebuiltWith(id, [&](NodeDecl& decl) {
        for (const auto& param : params) {
            auto given = std::find_if(decl.params.begin(), decl.params.end(),
                                      [&](const auto& old) { return old.first == param.first; });
            if (given == decl.params.end())
                decl.params.push_back(param);
            else
                given->second = param.second;
        }
    });
}

std::shared_ptr<const Graph> Graph::withImage(const std::string& id, MemoryImage image) const {
    auto pixels = std::make_shared<const MemoryImage>(std::move(image));
    return rebuiltWith(id, [&](NodeDecl& decl) {
        decl.type = "InMemory";
        decl.params.clear();
        decl.image = pixels;
    });
}

// A missing file gets a marker: reading it fails with the real error.
std::string fileVersion(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return path + "|missing";
    auto time = [](const timespec& t) { return std::to_string(t.tv_sec) + "." + std::to_string(t.tv_nsec); };
    return path + "|" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino) + "|" + std::to_string(st.st_size) +
           "|" + time(st.st_mtim) + "|" + time(st.st_ctim);
}

std::vector<uint64_t> Graph::renderKeys(const std::vector<int>& nodes, const RenderSettings& settings,
                                        int tileSize) const {
    std::vector<uint64_t> keys(entries_.size(), 0);
    for (int n : nodes) {
        const Entry& entry = entries_[size_t(n)];
        uint64_t h = fnv1a(fnv1a(entry.hash, std::to_string(tileSize)), entry.node->renderIdentity(settings));
        for (const std::string& file : entry.node->filesRead()) h = fnv1a(h, fileVersion(file));
        for (int src : entry.inputs) h = fnv1a(h, src < 0 ? std::string("-") : std::to_string(keys[size_t(src)]));
        keys[size_t(n)] = h;
    }
    return keys;
}

int Graph::find(const std::string& id) const {
    auto it = index_.find(id);
    return it == index_.end() ? -1 : it->second;
}

std::vector<int> Graph::outputs() const {
    std::vector<int> out;
    for (size_t i = 0; i < entries_.size(); ++i)
        if (entries_[i].node->isOutput()) out.push_back(int(i));
    return out;
}

GraphBuilder& GraphBuilder::add(std::string id, std::string type, Value::Map params) {
    NodeDecl decl;
    decl.id = std::move(id);
    decl.type = std::move(type);
    decl.params = std::move(params);
    decls_.push_back(std::move(decl));
    return *this;
}

GraphBuilder& GraphBuilder::addImage(std::string id, MemoryImage image) {
    NodeDecl decl;
    decl.id = std::move(id);
    decl.type = "InMemory";
    decl.image = std::make_shared<const MemoryImage>(std::move(image));
    decls_.push_back(std::move(decl));
    return *this;
}

std::shared_ptr<const Graph> GraphBuilder::build(const NodeRegistry& registry) const {
    return Graph::build(decls_, registry);
}

}  // namespace filmcomp
