#include <filmcomp/engine.h>

#include <filmcomp/animation.h>

#include "engine/tile_cache.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <ctime>
#include <deque>
#include <map>
#include <cmath>
#include <mutex>
#include <new>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace filmcomp {

using engine::CacheEntry;
using engine::TileCache;
using engine::TileKey;
using engine::TileKeyHash;
using engine::TilePtr;

namespace {

using Clock = std::chrono::steady_clock;

int64_t nanosSince(Clock::time_point start) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
}

// Node times are this thread's CPU time, not wall time: on a busy machine a thread waiting for a
// core would otherwise bill the wait to whatever node it was running.
int64_t threadCpuNanos() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// Runs node code, turning whatever it throws into an Error that names the node.
template <class Fn>
auto attributed(const Graph::Entry& entry, Fn fn) {
    try {
        return fn();
    } catch (const Cancelled&) {
        throw;  // the render's, not the node's
    } catch (const Error& e) {
        throw e.withContext(entry.decl.id, entry.decl.where);
    } catch (const std::bad_alloc&) {
        throw Error("out of memory (lower settings.cache_mb, the image size or the thread count)",
                    entry.decl.where, entry.decl.id);
    } catch (const std::exception& e) {
        throw Error(e.what(), entry.decl.where, entry.decl.id);
    }
}

// Tiles are computed by recursion through their inputs (compute -> input -> fetch -> compute),
// a few kilobytes of stack per node of a chain. So that a graph of any depth fits in a thread's
// stack, the tiles of every node whose depth is a multiple of this are computed first, in
// topological order: no recursion then runs through more nodes than this before it meets a
// computed tile. Shallower graphs (all real comps) never pay for it.
constexpr int kCheckpointDepth = 128;

struct NodeCounters {
    std::atomic<long long> tiles{0};
    std::atomic<long long> skipped{0};
    std::atomic<int64_t> nanos{0};
    std::mutex eventsMutex;
    std::map<std::string, long long> events;

    void add(const std::string& event, long long n) {
        std::lock_guard<std::mutex> lock(eventsMutex);
        events[event] += n;
    }
};

// A node's input slots as its contexts resolve them: the index of the source node, or -1.
class InputSlots {
public:
    explicit InputSlots(const Graph::Entry& entry) : entry_(entry) {}
    int source(size_t slot) const { return slot < entry_.inputs.size() ? entry_.inputs[slot] : -1; }
    int checked(size_t slot) const {
        const int src = source(slot);
        if (src < 0) throw Error("input slot " + std::to_string(slot) + " is not connected");
        return src;
    }

private:
    const Graph::Entry& entry_;
};

// A node's plan for the render, made once however many threads ask for it first.
struct PlanSlot {
    tbb::collaborative_once_flag once;
    PlanPtr plan;
};

const PlanPtr& emptyPlan() {
    static const PlanPtr plan = std::make_shared<const Plan>();
    return plan;
}

// How far one render is, in units of work: one per tile the render computes (tiles found in the
// cache are not counted), and for each sink, its write (OutputContextImpl). The fraction is
// worked out and reported under one lock, so the callback sees values that never decrease even
// when threads finish tiles at once; the last is exactly 1. Without a callback it only counts.
class RenderProgress {
public:
    explicit RenderProgress(const std::function<void(double)>& report) : report_(report) {}

    // All of it before the first advance(), so that no fraction reported is too large.
    void expect(double units) {
        std::lock_guard<std::mutex> lock(mutex_);
        total_ += units;
    }
    void advance(double units) {
        std::lock_guard<std::mutex> lock(mutex_);
        done_ += units;
        // A write's parts add up in floating point and may overshoot; finish() says when it is all.
        if (total_ > 0) show(std::min(done_ / total_, 1.0));
    }
    void finish() {
        std::lock_guard<std::mutex> lock(mutex_);
        show(1.0);
    }

private:
    void show(double fraction) {
        if (fraction <= shown_ || !report_) return;
        shown_ = fraction;
        report_(fraction);
    }

    const std::function<void(double)>& report_;
    std::mutex mutex_;
    double total_ = 0, done_ = 0, shown_ = 0;
};

}  // namespace

struct Engine::Impl {
    struct TileRef { int node, tx, ty; };

    // One demand pass and the fetches it counted. The pins it takes are given back as the tiles
    // are used, and whatever is left when it ends (a tile another render computed first, a
    // failed render) is given back then.
    struct Request {
        struct Pin {
            // Dropped (atomically: other threads of the request read it) once the request has
            // made every use it counted, so that the cache alone decides how long the tile stays:
            // held here to the render's end, every tile of a frame outlived its eviction.
            std::shared_ptr<CacheEntry> entry;
            std::atomic<long> uses{0};
            std::vector<TileKey> inputs;  // the input tiles the demand pass pinned to compute it
            std::atomic<bool> computedHere{false};
        };
        explicit Request(Impl& e) : engine(e) {}
        ~Request() {
            for (auto& [k, pin] : pins) {
                const long left = pin.uses.load();
                if (left > 0) engine.cache.unpin(k, pin.entry, left);
                engine.unreleasedUses += left;
            }
        }
        Request(const Request&) = delete;
        Request& operator=(const Request&) = delete;

        // After the demand pass: the tiles this request will compute (unless another render
        // computes one first) are expected of `p`, and each counts when computed.
        void track(RenderProgress& p) {
            size_t toCompute = 0;
            for (const auto& kv : pins) toCompute += kv.second.entry->computed.load() ? 0 : 1;
            p.expect(double(toCompute));
            progress = &p;
        }

        Impl& engine;
        // Filled by the demand pass only; while tiles are computed it is only read.
        std::unordered_map<TileKey, Pin, TileKeyHash> pins;
        std::vector<TileRef> checkpoints;  // found by the demand pass, not yet computed
        // Null for prepare()'s analyses: their tiles were computed before the render's total was
        // known, during its demand pass, and are not part of it.
        RenderProgress* progress = nullptr;
    };

    std::shared_ptr<const Graph> graph;
    RenderOptions options;
    Value camera;  // options.settings.camera as given, maybe keyframed
    std::shared_ptr<Cache> cacheOwner;
    TileCache& cache;
    tbb::task_arena arena;
    std::unique_ptr<NodeCounters[]> counters;
    std::vector<int> depth;  // 1 + the longest chain of inputs above the node
    RenderStats stats;

    // Per render: images are described, keyed and planned again each time, since files and
    // settings may have changed.
    std::vector<std::optional<ImageInfo>> infos;
    std::vector<uint64_t> keys;
    std::unique_ptr<PlanSlot[]> plans;
    std::vector<std::vector<std::string>> notes;  // from prepare()
    std::vector<int> tileEdges;                    // per node, see settleTileEdges()
    std::atomic<long long> unreleasedUses{0};

    Impl(std::shared_ptr<const Graph> g, RenderOptions o)
        : graph(std::move(g)),
          options(std::move(o)),
          camera(options.settings.camera),
          cacheOwner(options.cache ? options.cache : Cache::process()),
          cache(cacheOwner->impl().tiles),
          arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic),
          counters(new NodeCounters[graph->size()]),
          depth(graph->size(), 1),
          infos(graph->size()),
          notes(graph->size()) {
        if (options.tileSize < 1) throw Error("tile size must be positive");
        if (!options.settings.frame) options.settings.frame = graph->frame();
        atFrame(options.settings.frame);
        for (int n : graph->topologicalOrder())
            for (int src : entry(n).inputs)
                if (src >= 0) depth[size_t(n)] = std::max(depth[size_t(n)], depth[size_t(src)] + 1);
    }

    const Graph::Entry& entry(int n) const { return graph->entry(size_t(n)); }

    // The graph and the camera at `frame` (none: a still, which must not be keyframed).
    void atFrame(std::optional<int> frame) {
        if (frame) graph = graph->atFrame(*frame);
        options.settings.frame = frame;
        settleTileEdges();
        // Descriptions asked for outside a render (info(), validate) were of the other frame.
        for (auto& described : infos) described.reset();
        if (!isAnimated(camera)) return;
        if (!frame)
            throw Error("settings.camera is keyframed, so the scene renders frames: give --frames or settings.frames",
                        camera.where);
        options.settings.camera = filmcomp::atFrame(camera, *frame);
    }

    bool cancelled() const { return options.cancel && options.cancel->cancelled(); }
    void checkCancelled() const {
        if (cancelled()) throw Cancelled();
    }

    // Inputs are described first by an explicit depth-first walk that stops at described nodes,
    // not by recursion: a chain of any length describes itself with a flat stack, each node once.
    const ImageInfo& info(int n) {
        std::vector<std::pair<int, size_t>> stack;  // node, next input slot to look at
        if (!infos[size_t(n)]) stack.push_back({n, 0});
        while (!stack.empty()) {
            const int m = stack.back().first;
            const std::vector<int>& inputs = entry(m).inputs;
            size_t slot = stack.back().second;
            while (slot < inputs.size() && (inputs[slot] < 0 || infos[size_t(inputs[slot])])) ++slot;
            stack.back().second = slot;
            if (slot < inputs.size()) {
                stack.push_back({inputs[slot], 0});
                continue;
            }
            infos[size_t(m)] = describe(m);
            stack.pop_back();
        }
        return *infos[size_t(n)];
    }

    ImageInfo describe(int n) const {
        std::vector<const ImageInfo*> inputs;
        for (int src : entry(n).inputs) inputs.push_back(src >= 0 ? &*infos[size_t(src)] : nullptr);
        ImageInfo described = attributed(entry(n), [&] { return entry(n).node->info(inputs); });
        // Checked before any pixel is allocated, so an absurd size (a typo, a hostile file header,
        // two images far apart) is one clear error instead of std::bad_alloc mid-render.
        const Box2i& box = described.dataWindow;
        if (box.area() > options.maxImagePixels) {
            const std::vector<std::string> files = entry(n).node->filesRead();
            const std::string image = files.empty() ? "the image" : "the image of '" + files.front() + "'";
            throw Error(image + " would be " + std::to_string(box.width()) + " x " + std::to_string(box.height()) +
                            " = " + std::to_string(box.area()) + " pixels, over the limit of " +
                            std::to_string(options.maxImagePixels) + " pixels per image (settings.max_image_pixels)",
                        entry(n).decl.where, entry(n).decl.id);
        }
        return described;
    }

    // Nodes the roots depend on, in topological order.
    std::vector<int> needed(const std::vector<int>& roots) const {
        std::vector<char> mark(graph->size(), 0);
        std::vector<int> stack(roots);
        while (!stack.empty()) {
            int n = stack.back();
            stack.pop_back();
            if (mark[size_t(n)]) continue;
            mark[size_t(n)] = 1;
            for (int src : entry(n).inputs)
                if (src >= 0) stack.push_back(src);
        }
        std::vector<int> order;
        for (int n : graph->topologicalOrder())
            if (mark[size_t(n)]) order.push_back(n);
        return order;
    }

    // Node n's tile edge (tileEdges, settled per frame).
    int tileEdge(int n) const { return tileEdges[size_t(n)]; }

    // What a node asks for (Node::tileSize), and at least its inputs' largest: downstream of a
    // node with big tiles every tile then reads one of its tiles, where smaller consumers would
    // wait for the one thread computing the tile they share.
    void settleTileEdges() {
        tileEdges.assign(graph->size(), options.tileSize);
        for (int n : graph->topologicalOrder()) {
            const int asked = entry(n).node->tileSize(options.tileSize);
            int edge = asked > 0 ? asked : options.tileSize;
            for (int src : entry(n).inputs)
                if (src >= 0) edge = std::max(edge, tileEdges[size_t(src)]);
            tileEdges[size_t(n)] = edge;
        }
    }

    Box2i tileBox(int n, int tx, int ty) const {
        const int t = tileEdge(n);
        return intersect(Box2i{tx * t, ty * t, (tx + 1) * t, (ty + 1) * t}, infos[size_t(n)]->dataWindow);
    }

    template <class Fn>
    void forEachTile(int n, const Box2i& region, Fn fn) const {
        const Box2i clip = intersect(region, infos[size_t(n)]->dataWindow);
        if (clip.empty()) return;
        const int t = tileEdge(n);
        for (int ty = floorDiv(clip.y0, t); ty * t < clip.y1; ++ty)
            for (int tx = floorDiv(clip.x0, t); tx * t < clip.x1; ++tx) fn(tx, ty);
    }

    TileKey key(int n, int tx, int ty) const { return {keys[size_t(n)], tx, ty}; }

    // The node's plan for this render, made by its prepare() the first time it is asked for.
    const Plan& plan(int n);

    // The demand pass: counts how often each tile will be fetched by the requests, so that the
    // cache keeps it exactly until its last consumer has read it. Tiles already computed are
    // not expanded: their inputs will not be needed (nor their nodes' plans).
    void demand(Request& r, const std::vector<std::pair<int, Box2i>>& requests) {
        std::vector<TileRef> stack;
        // Not a structured binding: C++17 lambdas cannot capture those (clang rejects it).
        for (const auto& request : requests) {
            const int n = request.first;
            forEachTile(n, request.second, [&](int tx, int ty) { stack.push_back({n, tx, ty}); });
        }
        while (!stack.empty()) {
            checkCancelled();
            const TileRef item = stack.back();
            stack.pop_back();
            const TileKey k = key(item.node, item.tx, item.ty);
            auto [it, first] = r.pins.try_emplace(k);
            Request::Pin& pin = it->second;
            if (first) pin.entry = cache.pin(k, 1);
            else pin.entry->pendingUses.fetch_add(1);
            pin.uses.fetch_add(1);
            if (!first || pin.entry->computed.load()) continue;
            if (depth[size_t(item.node)] % kCheckpointDepth == 0) r.checkpoints.push_back(item);
            const Graph::Entry& en = entry(item.node);
            const Plan& p = plan(item.node);
            const Box2i box = tileBox(item.node, item.tx, item.ty);
            // A tile that is its input's pulls that input tile alone.
            const int same = attributed(en, [&] {
                const int slot = en.node->identityInput(box, p);
                return slot < 0 ? -1 : InputSlots(en).checked(size_t(slot));
            });
            if (same >= 0) {
                // On the same grid that is one tile; else the input tiles under this one
                // (TileContextImpl::forwardInput copies them).
                const auto pull = [&](int tx, int ty) {
                    stack.push_back({same, tx, ty});
                    pin.inputs.push_back(key(same, tx, ty));
                };
                if (tileEdge(same) == tileEdge(item.node)) pull(item.tx, item.ty);
                else forEachTile(same, box, pull);
                continue;
            }
            // A tile computes holding each input tile once, however many of its slots read it
            // (Merge in: a, b: a), so each is one use. One slot's tiles are distinct already.
            const bool slotsMayShare = en.inputs.size() > 1;
            std::unordered_set<TileKey, TileKeyHash> inputs;
            for (size_t slot = 0; slot < en.inputs.size(); ++slot) {
                const int src = en.inputs[slot];
                if (src < 0) continue;
                const Box2i need = attributed(en, [&] { return en.node->inputRegion(slot, box, p); });
                forEachTile(src, need, [&](int tx, int ty) {
                    if (slotsMayShare && !inputs.insert(key(src, tx, ty)).second) return;
                    stack.push_back({src, tx, ty});
                    pin.inputs.push_back(key(src, tx, ty));
                });
            }
        }
    }

    // Computes the checkpoint tiles the demand pass found, shallowest first. They stay pinned by
    // the uses the demand pass counted, which their consumers release.
    void computeCheckpoints(Request& r) {
        std::vector<TileRef>& points = r.checkpoints;
        std::stable_sort(points.begin(), points.end(),
                         [&](const TileRef& a, const TileRef& b) { return depth[size_t(a.node)] < depth[size_t(b.node)]; });
        for (size_t first = 0; first < points.size();) {
            size_t last = first;
            while (last < points.size() && depth[size_t(points[last].node)] == depth[size_t(points[first].node)]) ++last;
            // Not released: the pin is the consumers' use, counted by the demand pass.
            tbb::parallel_for(first, last, [&](size_t i) { fetch(r, points[i].node, points[i].tx, points[i].ty); });
            first = last;
        }
        points.clear();
    }

    TilePtr compute(Request& r, int n, int tx, int ty, CacheEntry& slot);

    // Fetches a tile, computing it once however many threads (of any render) ask; the caller
    // releases it.
    TilePtr fetch(Request& r, int n, int tx, int ty) {
        const TileKey k = key(n, tx, ty);
        auto it = r.pins.find(k);
        const std::shared_ptr<CacheEntry> demanded = it == r.pins.end() ? nullptr : std::atomic_load(&it->second.entry);
        if (!demanded) {
            // Not demanded, or past the uses counted (cannot happen while inputRegion() and
            // compute() agree): pinned just for this use, and given back however the fetch ends.
            struct JustThisUse {
                TileCache& cache;
                const TileKey& key;
                std::shared_ptr<CacheEntry> entry;
                ~JustThisUse() { cache.unpin(key, entry, 1); }
            } use{cache, k, cache.pin(k, 1)};
            return fetchEntry(r, n, tx, ty, *use.entry, nullptr);
        }
        return fetchEntry(r, n, tx, ty, *demanded, &it->second);
    }

    TilePtr fetchEntry(Request& r, int n, int tx, int ty, CacheEntry& e, Request::Pin* pin) {
        tbb::collaborative_call_once(e.once, [&] {
            if (pin) pin->computedHere.store(true);
            e.tile = compute(r, n, tx, ty, e);
            e.computed.store(true);
            if (pin && r.progress) r.progress->advance(1);
        });
        return e.tile;
    }

    // One use of a tile the request demanded is done. When it was the last and the tile was
    // computed elsewhere (by another render, or a nested request of prepare()), the uses the
    // demand pass counted for computing it will never come: they are given back too, and so on
    // up its inputs (without recursion: chains may be very long).
    void release(Request& r, const TileKey& done) {
        std::vector<TileKey> keys{done};
        while (!keys.empty()) {
            const TileKey k = keys.back();
            keys.pop_back();
            auto it = r.pins.find(k);
            if (it == r.pins.end()) continue;
            Request::Pin& pin = it->second;
            // Loaded before this use is given back: the thread giving back the last one drops it.
            const std::shared_ptr<CacheEntry> entry = std::atomic_load(&pin.entry);
            const long before = pin.uses.fetch_sub(1);
            if (before <= 0) {
                pin.uses.fetch_add(1);  // more fetches than demanded: nothing of ours to give back
                continue;
            }
            cache.unpin(k, entry, 1);
            if (before > 1) continue;
            std::atomic_store(&pin.entry, std::shared_ptr<CacheEntry>());
            if (!pin.computedHere.load()) keys.insert(keys.end(), pin.inputs.begin(), pin.inputs.end());
        }
    }

    // Pixels of node n over `region` (zeros outside its data window): tiles fetched in parallel.
    ImageBuffer gather(Request& r, int n, const Box2i& region) {
        ImageBuffer out(region, int(infos[size_t(n)]->channels.size()));
        std::vector<std::pair<int, int>> tiles;
        forEachTile(n, region, [&](int tx, int ty) { tiles.emplace_back(tx, ty); });
        tbb::parallel_for(size_t(0), tiles.size(), [&](size_t i) {
            checkCancelled();
            out.copyFrom(*fetch(r, n, tiles[i].first, tiles[i].second));
            release(r, key(n, tiles[i].first, tiles[i].second));
        });
        return out;
    }

    // A complete request: demand, then gather. For Engine::render and for prepare()'s analysis.
    ImageBuffer request(int n, const Box2i& region, RenderProgress* progress = nullptr) {
        Request r(*this);
        demand(r, {{n, region}});
        if (progress) r.track(*progress);
        computeCheckpoints(r);
        return gather(r, n, region);
    }

    void beginRender(const std::vector<int>& order) {
        for (size_t i = 0; i < graph->size(); ++i) {
            counters[i].tiles = 0;
            counters[i].skipped = 0;
            counters[i].nanos = 0;
            counters[i].events.clear();
            infos[i].reset();
            notes[i].clear();
        }
        stats = RenderStats{};
        unreleasedUses = 0;
        plans.reset(new PlanSlot[graph->size()]);
        for (int n : order) info(n);
        keys = graph->renderKeys(order, options.settings, options.tileSize);
    }

    void endRender(Clock::time_point start, const std::vector<int>& neededNodes) {
        plans.reset();  // per-render state (decoded bands, stain banks) goes with the render
        stats.cachedBytes = cache.heldBytes();
        stats.unreleasedTileUses = unreleasedUses;
        std::vector<char> isNeeded(graph->size(), 0);
        for (int n : neededNodes) isNeeded[size_t(n)] = 1;
        for (size_t i = 0; i < graph->size(); ++i) {
            NodeStats& s = stats.nodes[graph->entry(i).decl.id];
            s.tiles = counters[i].tiles;
            s.skippedTiles = counters[i].skipped;
            s.seconds = double(counters[i].nanos) * 1e-9;
            s.counts = counters[i].events;
            if (isNeeded[i]) s.notes = notes[i];
        }
        stats.seconds = double(nanosSince(start)) * 1e-9;
    }

    // Runs a whole render with statistics and cache bookkeeping, even when it fails.
    template <class Fn>
    void rendering(const std::vector<int>& roots, Fn fn) {
        const auto start = Clock::now();
        const std::vector<int> order = needed(roots);
        try {
            arena.execute([&] {
                beginRender(order);
                fn();
            });
        } catch (...) {
            endRender(start, order);
            throw;
        }
        endRender(start, order);
    }
};

namespace {

class PrepareContextImpl final : public PrepareContext, private InputSlots {
public:
    PrepareContextImpl(Engine::Impl& engine, int node) : InputSlots(engine.entry(node)), engine_(engine), node_(node) {}
    bool hasInput(size_t slot) const override { return source(slot) >= 0; }
    const ImageInfo& inputInfo(size_t slot) const override { return *engine_.infos[size_t(checked(slot))]; }
    const ImageInfo& outputInfo() const override { return *engine_.infos[size_t(node_)]; }
    const RenderSettings& settings() const override { return engine_.options.settings; }
    ImageBuffer input(size_t slot, const Box2i& region) override {
        const int64_t start = threadCpuNanos();
        ImageBuffer pixels = engine_.request(checked(slot), region);
        waitedNanos_ += threadCpuNanos() - start;  // billed to the nodes that computed it
        return pixels;
    }
    int64_t waitedNanos() const { return waitedNanos_; }
    void note(const std::string& text) override { engine_.notes[size_t(node_)].push_back(text); }
    void checkCancelled() const override { engine_.checkCancelled(); }

private:
    Engine::Impl& engine_;
    int node_;
    int64_t waitedNanos_ = 0;
};

// What a node sees while computing one tile. Input tiles are fetched once per context and
// released when it ends, so demand counts match fetches exactly.
class TileContextImpl final : public TileContext, private InputSlots {
public:
    TileContextImpl(Engine::Impl& engine, Engine::Impl::Request& request, int node, int tx, int ty)
        : InputSlots(engine.entry(node)), engine_(engine), request_(request), node_(node), tx_(tx), ty_(ty),
          tile_(engine.tileBox(node, tx, ty)) {}
    ~TileContextImpl() override {
        for (auto& held : held_) engine_.release(request_, held.first);
    }

    const Box2i& tile() const override { return tile_; }
    bool hasInput(size_t slot) const override { return source(slot) >= 0; }
    const ImageInfo& inputInfo(size_t slot) const override { return *engine_.infos[size_t(checked(slot))]; }
    const ImageInfo& outputInfo() const override { return *engine_.infos[size_t(node_)]; }

    ImageBuffer input(size_t slot, const Box2i& region) override {
        const int src = checked(slot);
        ImageBuffer out(region, int(inputInfo(slot).channels.size()));
        std::vector<std::pair<int, int>> tiles;
        engine_.forEachTile(src, region, [&](int tx, int ty) { tiles.emplace_back(tx, ty); });
        std::vector<TilePtr> got(tiles.size());
        // Upstream tiles not computed yet are computed in parallel; nested parallelism is safe
        // because waiting threads join the work of the tile they wait for.
        const int64_t start = threadCpuNanos();
        tbb::parallel_for(size_t(0), tiles.size(), [&](size_t i) { got[i] = hold(src, tiles[i]); });
        for (const TilePtr& t : got) out.copyFrom(*t);
        waitedNanos_ += threadCpuNanos() - start;
        return out;
    }

    const ImageBuffer& inputTile(size_t slot) override {
        const int src = checked(slot);
        // The input's tile of this cell is this tile exactly where both are cut on one grid and
        // their data windows agree here; it is held (and released) like any input tile.
        if (engine_.tileEdge(src) == engine_.tileEdge(node_) && engine_.tileBox(src, tx_, ty_) == tile_)
            return *hold(src, {tx_, ty_});
        return gathered_.emplace_back(input(slot, tile_));
    }

    ImageBuffer& output() override {
        if (!output_) output_.emplace(tile_, int(outputInfo().channels.size()));
        return *output_;
    }

    void forwardInput(size_t slot) override {
        const ImageInfo& in = inputInfo(slot);
        const ImageInfo& out = outputInfo();
        if (in.channels != out.channels || in.dataWindow != out.dataWindow)
            throw Error("internal: forwardInput needs the same channels and data window as the input");
        const int src = checked(slot);
        passedThrough_ = true;
        // An input cut on another grid (Node::tileSize) has no tile of this box to hand on.
        if (engine_.tileEdge(src) != engine_.tileEdge(node_)) return output().copyFrom(input(slot, tile_));
        const int64_t start = threadCpuNanos();
        forwarded_ = hold(src, {tx_, ty_});
        waitedNanos_ += threadCpuNanos() - start;
    }

    void count(const std::string& event, long long n) override {
        if (n != 0) engine_.counters[size_t(node_)].add(event, n);
    }
    void checkCancelled() const override { engine_.checkCancelled(); }

    TilePtr result() {
        if (forwarded_) return forwarded_;
        return std::make_shared<const ImageBuffer>(std::move(output()));
    }
    bool wasForwarded() const { return forwarded_ != nullptr; }
    bool passedThrough() const { return passedThrough_; }  // forwarded, or copied from another grid
    int64_t waitedNanos() const { return waitedNanos_; }

private:
    TilePtr hold(int src, std::pair<int, int> t) {
        const TileKey k = engine_.key(src, t.first, t.second);
        {
            std::lock_guard<std::mutex> lock(mutex_);
            auto it = held_.find(k);
            if (it != held_.end()) return it->second;
        }
        TilePtr fetched = engine_.fetch(request_, src, t.first, t.second);
        std::lock_guard<std::mutex> lock(mutex_);
        auto [it, inserted] = held_.emplace(k, fetched);
        if (!inserted) engine_.release(request_, k);  // another thread of ours got it
        return it->second;
    }

    Engine::Impl& engine_;
    Engine::Impl::Request& request_;
    int node_, tx_, ty_;
    Box2i tile_;
    std::optional<ImageBuffer> output_;
    std::deque<ImageBuffer> gathered_;  // inputTile()'s copies, where it cannot share
    TilePtr forwarded_;
    bool passedThrough_ = false;
    std::mutex mutex_;
    std::unordered_map<TileKey, TilePtr, TileKeyHash> held_;
    std::atomic<int64_t> waitedNanos_{0};
};

// Gives the pages of freed blocks back to the system. The tiles of a band just written were
// freed, but glibc keeps freed heap pages in the process: as tiles of several sizes come and go
// (Defocus's big ones among them, Node::tileSize) the 4K Defocus scene peaks 808 MiB without
// this and 590 MiB with it. The pages given back are faulted in again by later tiles, which costs
// that scene about 10% of its time (2026-12-25, docs/benchmarks.md): the memory bound comes first.
void returnFreedMemory() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
}

// A sink's write counts as `units` of its render's progress, in the parts it reports.
class OutputContextImpl final : public OutputContext {
public:
    OutputContextImpl(Engine::Impl& engine, Engine::Impl::Request& request, int node, RenderProgress& progress,
                      double units)
        : engine_(engine), request_(request), node_(node), progress_(progress), units_(units),
          gathered_(engine.infos[size_t(node)]->dataWindow.y0) {}
    const ImageInfo& info() const override { return *engine_.infos[size_t(node_)]; }
    // Whole rows of tiles are gathered, each once, and kept until the rows asked for pass them.
    ImageBuffer rows(int y0, int y1) const override {
        const Box2i window = info().dataWindow;
        ImageBuffer out(Box2i{window.x0, y0, window.x1, std::max(y0, y1)}, int(info().channels.size()));
        if (y0 < asked_) throw std::logic_error("OutputContext::rows: rows asked for again, or out of order");
        asked_ = std::max(y0, y1);
        const int to = std::min(y1, window.y1);
        if (to > gathered_) {
            const int t = engine_.tileEdge(node_);
            const int end = std::min(window.y1, (floorDiv(to - 1, t) + 1) * t);
            held_.push_back(engine_.gather(request_, node_, Box2i{window.x0, gathered_, window.x1, end}));
            gathered_ = end;
        }
        for (const ImageBuffer& band : held_) out.copyFrom(band);
        while (!held_.empty() && held_.front().box().y1 <= y1) held_.erase(held_.begin());
        returnFreedMemory();
        return out;
    }
    bool cancelled() const override { return engine_.cancelled(); }
    // Only the writing thread calls it (OIIO's callback runs on the thread that writes).
    void progress(double fraction) const override {
        fraction = std::min(fraction, 1.0);
        if (fraction <= written_) return;  // a repeat costs a comparison, not the lock
        progress_.advance((fraction - written_) * units_);
        written_ = fraction;
    }

private:
    Engine::Impl& engine_;
    Engine::Impl::Request& request_;
    int node_;
    RenderProgress& progress_;
    double units_;
    mutable double written_ = 0;
    mutable int asked_ = INT_MIN;  // the end of the rows asked for last
    mutable int gathered_;         // rows above this are gathered
    mutable std::vector<ImageBuffer> held_;  // gathered bands some rows of which are still to come
};

}  // namespace

const Plan& Engine::Impl::plan(int n) {
    PlanSlot& slot = plans[size_t(n)];
    tbb::collaborative_call_once(slot.once, [&] {
        PrepareContextImpl ctx(*this, n);
        const int64_t start = threadCpuNanos();
        PlanPtr made = attributed(entry(n), [&] { return entry(n).node->prepare(ctx); });
        counters[size_t(n)].nanos += threadCpuNanos() - start - ctx.waitedNanos();
        slot.plan = made ? std::move(made) : emptyPlan();
    });
    return *slot.plan;
}

TilePtr Engine::Impl::compute(Request& r, int n, int tx, int ty, CacheEntry& slot) {
    checkCancelled();
    const Graph::Entry& en = entry(n);
    const Plan& p = plan(n);
    TileContextImpl ctx(*this, r, n, tx, ty);
    const int64_t start = threadCpuNanos();
    attributed(en, [&] {
        const int same = en.node->identityInput(ctx.tile(), p);
        if (same >= 0) ctx.forwardInput(size_t(same));
        else en.node->compute(ctx, p);
        return 0;
    });
    NodeCounters& c = counters[size_t(n)];
    c.nanos += threadCpuNanos() - start - ctx.waitedNanos();
    c.tiles += 1;
    if (ctx.passedThrough()) c.skipped += 1;
    TilePtr tile = ctx.result();
    cache.added(slot, ctx.wasForwarded() ? 0 : tile->bytes());
    return tile;
}

Engine::Engine(std::shared_ptr<const Graph> graph, RenderOptions options)
    : impl_(std::make_unique<Impl>(std::move(graph), std::move(options))) {}

Engine::~Engine() = default;

const Graph& Engine::graph() const { return *impl_->graph; }

void Engine::setFrame(int frame) { impl_->atFrame(frame); }

namespace {
int nodeIndex(const Graph& graph, const std::string& id) {
    const int n = graph.find(id);
    if (n < 0) throw Error("no node '" + id + "' in the graph");
    return n;
}
}  // namespace

ImageInfo Engine::info(const std::string& nodeId) { return impl_->info(nodeIndex(*impl_->graph, nodeId)); }

ImageBuffer Engine::render(const std::string& nodeId, const Box2i& region) {
    const int n = nodeIndex(*impl_->graph, nodeId);
    ImageBuffer result;
    impl_->rendering({n}, [&] {
        const Box2i box = region.empty() ? impl_->info(n).dataWindow : region;
        RenderProgress progress(impl_->options.progress);
        result = impl_->request(n, box, &progress);
        progress.finish();
    });
    return result;
}

void Engine::renderOutputs(const std::vector<std::string>& outputs) {
    std::vector<int> sinks;
    for (const std::string& id : outputs) {
        const int n = nodeIndex(*impl_->graph, id);
        if (!impl_->entry(n).node->isOutput())
            throw Error("'" + id + "' is a " + impl_->entry(n).decl.type + " node, not an output");
        sinks.push_back(n);
    }
    if (outputs.empty()) sinks = impl_->graph->outputs();
    if (sinks.empty()) throw Error("the graph has no output (Write) node to render");

    impl_->rendering(sinks, [&] {
        // The sinks' plans first: a scene whose output cannot be written fails before any pixel.
        for (int n : sinks) impl_->plan(n);
        // One demand pass for all outputs, so tiles they share are computed once.
        Impl::Request r(*impl_);
        std::vector<std::pair<int, Box2i>> requests;
        for (int n : sinks) requests.emplace_back(n, impl_->info(n).dataWindow);
        impl_->demand(r, requests);
        RenderProgress progress(impl_->options.progress);
        r.track(progress);
        // Writing a sink's file weighs as much as computing its tiles once, one unit per tile:
        // converting, encoding and compressing visit each pixel once, as a light node does. A
        // rough cost, but one that grows with the image, so the fraction keeps moving while a
        // large file is written instead of waiting there before jumping to the end.
        std::vector<double> writeUnits;
        for (int n : sinks) {
            size_t tiles = 0;
            impl_->forEachTile(n, impl_->info(n).dataWindow, [&](int, int) { ++tiles; });
            writeUnits.push_back(double(tiles));
            progress.expect(double(tiles));
        }
        impl_->computeCheckpoints(r);
        for (size_t i = 0; i < sinks.size(); ++i) {
            const int n = sinks[i];
            const Graph::Entry& en = impl_->entry(n);
            ImageBuffer image = en.node->streamsOutput() ? ImageBuffer() : impl_->gather(r, n, impl_->info(n).dataWindow);
            const OutputContextImpl ctx(*impl_, r, n, progress, writeUnits[i]);
            const int64_t start = threadCpuNanos();
            attributed(en, [&] { en.node->writeOutput(std::move(image), impl_->plan(n), ctx); return 0; });
            impl_->counters[size_t(n)].nanos += threadCpuNanos() - start;
            ctx.progress(1.0);  // however much of it the sink reported
        }
        progress.finish();
    });
}

const RenderStats& Engine::stats() const { return impl_->stats; }

}  // namespace filmcomp
