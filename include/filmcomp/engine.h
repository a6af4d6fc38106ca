#pragma once
// Pull-based, lazy, tiled evaluation. A request names nodes and regions; only the tiles they need,
// transitively, are computed, in parallel with TBB, each exactly once however many renders ask,
// and results are kept in a byte-budgeted Cache shared by every Engine of the process.
//
// An Engine renders one graph, one render at a time; any number of Engines may render one graph
// (or graphs sharing nodes) at the same time, from different threads.
#include <filmcomp/api.h>
#include <filmcomp/cache.h>
#include <filmcomp/graph.h>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace filmcomp {

// Asks renders to stop: cancel() may be called from any thread, and from a signal handler (it is
// one lock-free atomic store). Renders check it between tiles and inside long ones, and then end
// by throwing Cancelled, leaving no output file behind.
class FILMCOMP_API CancelToken {
public:
    void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
    bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> cancelled_{false};
    static_assert(std::atomic<bool>::is_always_lock_free, "cancel() must be safe in a signal handler");
};

struct FILMCOMP_API RenderOptions {
    int threads = 0;      // 0 = all cores
    int tileSize = 128;
    std::shared_ptr<Cache> cache;  // null = Cache::process()
    std::shared_ptr<const CancelToken> cancel;  // null = renders run to the end
    // Largest data window of any node, in pixels (16384 x 16384 by default): checked when images
    // are described, before any pixel is allocated.
    int64_t maxImagePixels = int64_t(1) << 28;
    RenderSettings settings;
    // Called with the fraction of the render done, from the rendering threads, serialised. It
    // counts every tile the render computes (tiles found in the cache are not counted) and, in
    // renderOutputs, the writing of each file, weighed like computing that sink's tiles once.
    // Values only increase, and a render that finishes reports 1 last; tiles computed by a
    // prepare()'s analysis (e.g. Defocus's depth scan) come before the total is known and move
    // nothing.
    std::function<void(double)> progress;
};

struct FILMCOMP_API NodeStats {
    long long tiles = 0;         // tiles delivered (computed or passed through)
    long long skippedTiles = 0;  // of those, passed through without computing
    double seconds = 0;          // CPU time in this node's own code (prepare, tiles, writing), all threads
    std::vector<std::string> notes;
    std::map<std::string, long long> counts;  // TileContext::count() totals of this render
};

struct FILMCOMP_API RenderStats {
    std::map<std::string, NodeStats> nodes;  // every node of the graph, needed or not
    double seconds = 0;
    size_t cachedBytes = 0;  // tile memory the cache keeps for later renders (at most its budget)
    // Tile uses the demand pass counted that no consumer released: 0 after a render that finished,
    // which is how tests see that every tile was unpinned as soon as its last consumer was done.
    long long unreleasedTileUses = 0;
};

class FILMCOMP_API Engine {
public:
    Engine(std::shared_ptr<const Graph> graph, RenderOptions options = {});
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    const Graph& graph() const;  // at the current frame
    ImageInfo info(const std::string& nodeId);

    // Renders from now on are of `frame` of a shot: the graph at that frame (Graph::atFrame) and
    // settings.camera resolved there. What does not depend on the frame keeps its cached tiles.
    // The engine starts at the graph's own frame (RenderOptions::settings.frame, if given, wins).
    // Not while a render of this Engine runs; a reference from graph() is of the frame before.
    void setFrame(int frame);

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
