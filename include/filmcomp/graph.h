#pragma once
// An immutable, validated node graph. Built from declarations (by the scene loader or by code);
// construction checks types, parameters, connections and cycles, so a Graph that exists is sound.
#include <filmcomp/api.h>
#include <filmcomp/node.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace filmcomp {

class FILMCOMP_API Graph : public std::enable_shared_from_this<Graph> {
public:
    struct Entry {
        // Never changes (renders keep their state in plans), so the graphs of a shot's frames
        // share the nodes that do not depend on the frame.
        std::shared_ptr<const Node> node;
        NodeDecl decl;  // as the node was built: keyframed values resolved at decl.frame
        std::vector<int> inputs;  // per input slot: index of the source node, -1 if unconnected
        uint64_t hash = 0;        // hash(type, parameters, input hashes): the cache identity
    };

    // Throws filmcomp::Error (with the declaration's location) on any problem. Declarations may
    // hold keyframed values and frame-numbered files (animation.h, frames.h): they are resolved
    // at each declaration's `frame`, and are an error in a declaration without one. The registry
    // must outlive the graph (atFrame() builds nodes from it).
    static std::shared_ptr<const Graph> build(std::vector<NodeDecl> decls,
                                              const NodeRegistry& registry = NodeRegistry::builtin());

    // The same graph at another frame of a shot: the nodes whose declarations are keyframed or
    // name a frame-numbered file are built again at `frame`, the others are shared (so are their
    // cached tiles). Throws like build() when a node refuses its values at that frame.
    std::shared_ptr<const Graph> atFrame(int frame) const;
    // The frame the graph was built at; none for a still. A graph that does not depend on the
    // frame is every frame's: atFrame() gives it back as it is, with the frame it was built at.
    std::optional<int> frame() const { return frame_; }
    // Whether any node depends on the frame.
    bool animated() const;

    // The declarations the graph was built from (keyframed values unresolved), to build a changed
    // graph from: Graph::build(changed declarations).
    const std::vector<NodeDecl>& declarations() const { return declared_; }
    // The same graph, at the same frame, with node `id`'s parameters `params` set (others kept),
    // or with node `id` replaced by an InMemory node holding `image` (a Read of a scene fed from
    // memory, say). Throws Error naming `id` when there is no such node, and like build() when
    // the node refuses the values. Unchanged nodes keep their cached tiles (same hashes).
    std::shared_ptr<const Graph> withParams(const std::string& id, const Value::Map& params) const;
    std::shared_ptr<const Graph> withImage(const std::string& id, MemoryImage image) const;

    size_t size() const { return entries_.size(); }
    const Entry& entry(size_t index) const { return entries_[index]; }
    int find(const std::string& id) const;  // -1 when absent
    const std::vector<int>& topologicalOrder() const { return order_; }
    std::vector<int> outputs() const;  // the sink (Write) nodes, in declaration order

    // The complete cache key of each of `nodes` (a topologically ordered, input-closed set; the
    // others get 0) for a render with these settings and tile size: the node's hash mixed with
    // what its pixels depend on besides parameters (Node::renderIdentity, and the size and
    // modification time of every file it reads, looked at now) and its inputs' keys.
    std::vector<uint64_t> renderKeys(const std::vector<int>& nodes, const RenderSettings& settings,
                                     int tileSize) const;

private:
    Graph() = default;
    void makeNode(size_t index, std::optional<int> frame);
    void finish();  // checks the files and hashes the entries, once their nodes are made
    // Rebuilt from declarations changed by `change` at node `id`, at this graph's frame.
    std::shared_ptr<const Graph> rebuiltWith(const std::string& id, const std::function<void(NodeDecl&)>& change) const;

    const NodeRegistry* registry_ = nullptr;
    std::optional<int> frame_;
    std::vector<NodeDecl> declared_;      // as given to build(), for atFrame()
    std::vector<bool> frameDependent_;  // per entry: keyframed, or names a frame-numbered file
    std::vector<bool> namesSequence_;   // per entry: names a frame-numbered file
    std::vector<Entry> entries_;
    std::vector<int> order_;
    std::unordered_map<std::string, int> index_;  // by id
};

// Whether two paths name one file, existing or not (through symlinks, "..", hard links).
FILMCOMP_API bool sameFile(const std::string& a, const std::string& b);
// What a path names, for telling whether two paths are one file: device and inode when it
// exists (so symlinks, "..", and hard links agree), else its absolute path with symlinks resolved
// as far as it exists.
FILMCOMP_API std::string fileIdentity(const std::string& path);

// A file's contents as found now: path, device and inode, size, modification and change times
// (a tool renaming a new file over it, or rewriting it in place, gives another version).
FILMCOMP_API std::string fileVersion(const std::string& path);

// Convenience for building graphs in code without a scene file:
//   GraphBuilder g;
//   g.add("plate", "Checkerboard", {{"size", Value(Value::List{512, 512})}});
//   g.add("soft", "Defocus", {{"in", "plate"}, {"size", 12}});
//   auto graph = g.build();
class FILMCOMP_API GraphBuilder {
public:
    GraphBuilder& add(std::string id, std::string type, Value::Map params = {});
    // An InMemory source node holding `image`.
    GraphBuilder& addImage(std::string id, MemoryImage image);
    std::shared_ptr<const Graph> build(const NodeRegistry& registry = NodeRegistry::builtin()) const;

private:
    std::vector<NodeDecl> decls_;
};

}  // namespace filmcomp
