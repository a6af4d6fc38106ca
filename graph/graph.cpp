#include <filmcomp/graph.h>

#include <algorithm>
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
    std::string list = "id, type";
    for (const ParamSpec& p : type.params) list += ", " + p.name;
    return list;
}

// The structural type check every declaration gets, from the type's ParamSpecs; nodes check
// ranges and meaning themselves.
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
            if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
                std::string list;
                for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
                bad("one of " + list);
            }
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

}  // namespace

std::shared_ptr<const Graph> Graph::build(std::vector<NodeDecl> decls, const NodeRegistry& registry) {
    std::shared_ptr<Graph> graph(new Graph());
    std::map<std::string, int> indexOf;

    for (NodeDecl& decl : decls) {
        if (decl.id.empty()) throw Error("node without an 'id'", decl.where);
        if (indexOf.count(decl.id))
            throw Error("duplicate node id '" + decl.id + "' (first declared at " +
                            graph->entries_[indexOf[decl.id]].decl.where.str() + ")",
                        decl.where);
        const NodeType* type = registry.find(decl.type);
        if (!type) throw Error("unknown node type '" + decl.type + "' (see `filmcomp nodes`)", decl.where, decl.id);
        for (const auto& [key, value] : decl.params) {
            const ParamSpec* spec = findSpec(*type, key);
            if (!spec)
                throw Error("unknown key '" + key + "' for " + decl.type + " (accepted: " + knownKeys(*type) + ")",
                            value.where.known() ? value.where : decl.where, decl.id);
            try {
                checkParamKind(*spec, value);
            } catch (const Error& e) {
                throw e.withContext(decl.id, decl.where);
            }
        }
        for (const ParamSpec& spec : type->params)
            if (spec.required && !NodeParams(decl).has(spec.name))
                throw Error("missing required key '" + spec.name + "' for " + decl.type, decl.where, decl.id);

        Entry entry;
        try {
            entry.node = type->create(decl);
        } catch (const Error& e) {
            throw e.withContext(decl.id, decl.where);
        } catch (const std::exception& e) {
            throw Error(e.what(), decl.where, decl.id);
        }
        entry.decl = std::move(decl);
        indexOf[entry.decl.id] = int(graph->entries_.size());
        graph->entries_.push_back(std::move(entry));
    }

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
                std::string text = graph->entries_[size_t(next)].decl.id;
                for (auto it = path.rbegin(); it != path.rend() && *it != next; ++it)
                    text = graph->entries_[size_t(*it)].decl.id + " -> " + text;
                text = graph->entries_[size_t(next)].decl.id + " -> " + text;
                const Entry& at = graph->entries_[size_t(next)];
                throw Error("cycle in the graph: " + text, at.decl.where, at.decl.id);
            }
            path.push_back(next);
            seen.insert(next);
        }
    }
    graph->order_ = ready;

    // Hashes in topological order: inputs are hashed by their own hash, not their id, so two
    // identically built branches share cache entries.
    for (int i : graph->order_) {
        Entry& entry = graph->entries_[size_t(i)];
        const std::vector<std::string> slots = entry.node->inputSlots();
        // baseDir: the same relative file name means another file in another scene folder.
        uint64_t h = fnv1a(fnv1a(14695981039346656037ull, entry.decl.type), entry.decl.baseDir);
        for (const auto& [key, value] : entry.decl.params)
            if (std::find(slots.begin(), slots.end(), key) == slots.end())
                h = fnv1a(fnv1a(h, key), value.canonical());
        for (int src : entry.inputs)
            h = fnv1a(h, src < 0 ? std::string("-") : std::to_string(graph->entries_[size_t(src)].hash));
        entry.hash = h;
    }
    return graph;
}

int Graph::find(const std::string& id) const {
    for (size_t i = 0; i < entries_.size(); ++i)
        if (entries_[i].decl.id == id) return int(i);
    return -1;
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

std::shared_ptr<const Graph> GraphBuilder::build(const NodeRegistry& registry) const {
    return Graph::build(decls_, registry);
}

}  // namespace filmcomp
