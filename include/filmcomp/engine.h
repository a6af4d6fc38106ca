#pragma once
// Pull-based, lazy, tiled evaluation. A request names nodes and regions; only the tiles they need,
// transitively, are computed, in parallel with TBB, each exactly once per render, and results
// are kept in a byte-budgeted cache keyed by (node hash, tile) for later renders.
#include <filmcomp/graph.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace filmcomp {

struct RenderOptions {
    int threads = 0;      // 0 = all cores
    int tileSize = 128;
    size_t cacheBytes = size_t(1) << 30;  // what may stay cached once no pending request needs it
    // Largest data window of any node, in pixels (16384 x 16384 by default): checked when images
    // are described, before any pixel is allocated.
    int64_t maxImagePixels = int64_t(1) << 28;
    RenderSettings settings;
    // Called with the fraction done (0..1) from the rendering threads, serialised.
    std::function<void(double)> progress;
};

struct NodeStats {
    long long tiles = 0;         // tiles delivered (computed or passed through)
    long long skippedTiles = 0;  // of those, passed through without computing
    double seconds = 0;          // CPU time in this node's own code (prepare, tiles, writing), all threads
    std::vector<std::string> notes;
    std::map<std::string, long long> counts;  // TileContext::count() totals of this render
};

struct RenderStats {
    std::map<std::string, NodeStats> nodes;  // every node of the graph, needed or not
    double seconds = 0;
    size_t cachedBytes = 0;  // tile memory kept for later renders (at most RenderOptions::cacheBytes)
    // Tile uses the demand pass counted that no consumer released: 0 after a render that finished,
    // which is how tests see that every tile was unpinned as soon as its last consumer was done.
    long long unreleasedTileUses = 0;
};

class Engine {
public:
    Engine(std::shared_ptr<const Graph> graph, RenderOptions options = {});
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    const Graph& graph() const;
    ImageInfo info(const std::string& nodeId);

    // Pixels of one node over `region` (its whole data window when empty), into memory.
    ImageBuffer render(const std::string& nodeId, const Box2i& region = {});
    // Renders sink nodes (all Write nodes when `outputs` is empty) and lets them write.
    void renderOutputs(const std::vector<std::string>& outputs = {});

    // Statistics of the latest render call.
    const RenderStats& stats() const;

    struct Impl;  // engine/engine.cpp; public only so its helper classes there can name it

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace filmcomp
