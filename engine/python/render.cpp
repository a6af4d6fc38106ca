#include "bindings.h"

#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>

namespace filmcomp::python {

using namespace pybind11::literals;

namespace {

// How often a render in progress looks at Ctrl-C and reports progress to Python: quick enough
// to feel immediate, rare enough to cost nothing.
constexpr auto kPollInterval = std::chrono::milliseconds(50);

py::dict statsDict(const RenderStats& stats) {
    py::dict nodes;
    for (const auto& [id, node] : stats.nodes) {
        py::dict counts;
        for (const auto& [event, n] : node.counts) counts[text(event)] = n;
        nodes[text(id)] = py::dict("tiles"_a = node.tiles, "skipped_tiles"_a = node.skippedTiles,
                                   "seconds"_a = node.seconds, "notes"_a = texts(node.notes), "counts"_a = counts);
    }
    return py::dict("nodes"_a = nodes, "seconds"_a = stats.seconds, "cached_bytes"_a = stats.cachedBytes);
}

// The C++ Engine behind filmcomp.Engine. Renders run on a thread of their own while the calling
// thread, the GIL released, waits: so other Python threads run meanwhile, Ctrl-C is seen
// (Python only runs signal handlers between bytecodes, and the render is one call) and the
// progress callback is called from the caller's thread (never from the engine's threads).
class PyEngine {
public:
    PyEngine(std::shared_ptr<const Graph> graph, RenderOptions options)
        : graph_(std::move(graph)), options_(std::move(options)) {
        options_.progress = [this](double fraction) { fraction_.store(fraction, std::memory_order_relaxed); };
        renew();
    }

    std::shared_ptr<const Graph> graph() const { return engine_->graph().shared_from_this(); }
    // The Engine's rule: the frame set last, else the one the options gave, else the graph's own.
    std::optional<int> frame() const { return options_.settings.frame ? options_.settings.frame : graph_->frame(); }

    ImageInfo info(const std::string& node) {
        const Busy busy(busy_);
        return engine_->info(node);
    }

    void setFrame(int frame) {
        const Busy busy(busy_);
        engine_->setFrame(frame);
        options_.settings.frame = frame;
    }

    RenderedImage render(const std::string& node, py::object region, py::object progress) {
        Box2i box;
        if (!region.is_none()) {
            box = toBox(region, "region");
            // Engine::render takes an empty box for "the whole data window": not what was asked.
            if (box.empty())
                throw py::value_error("region " + py::repr(region).cast<std::string>() +
                                      " is empty: x1 must exceed x0 and y1 y0 (None renders the whole data window)");
        }
        ImageBuffer pixels;
        ImageInfo info;
        run(progress, [&] {
            pixels = engine_->render(node, box);
            info = engine_->info(node);  // described by the render: no work
        });
        return {node, std::move(pixels), std::move(info)};
    }

    py::list write(py::object outputs, py::object progress) {
        std::vector<std::string> ids;
        if (PyUnicode_Check(outputs.ptr())) {
            ids.push_back(outputs.cast<std::string>());
        } else if (!outputs.is_none()) {
            for (py::handle id : outputs) {
                if (!PyUnicode_Check(id.ptr())) throw py::type_error("outputs: node ids are str");
                ids.push_back(id.cast<std::string>());
            }
        }
        run(progress, [&] { engine_->renderOutputs(ids); });
        const Graph& graph = engine_->graph();
        std::vector<int> sinks;
        for (const std::string& id : ids) sinks.push_back(graph.find(id));
        if (ids.empty()) sinks = graph.outputs();
        py::list files;
        for (int n : sinks)
            for (const std::string& file : graph.entry(size_t(n)).node->filesWritten()) files.append(text(file));
        return files;
    }

    py::dict stats() {
        const Busy busy(busy_);
        return statsDict(engine_->stats());
    }

    // Called with the GIL held, as run() replaces the token with it held: no race on token_.
    void cancel() {
        if (busy_) token_->cancel();
    }

private:
    // An Engine renders one thing at a time; with the GIL released during renders, another
    // Python thread could otherwise start a second one.
    class Busy {
    public:
        explicit Busy(std::atomic<bool>& flag) : flag_(flag) {
            if (flag_.exchange(true))
                throw std::runtime_error("this Engine is rendering (in another thread): an Engine does one thing "
                                         "at a time, so give each thread an Engine of its own");
        }
        ~Busy() { flag_ = false; }
        Busy(const Busy&) = delete;
        Busy& operator=(const Busy&) = delete;

    private:
        std::atomic<bool>& flag_;
    };

    // A cancelled token stays cancelled (CancelToken has no reset), and the C++ Engine keeps the
    // one it was made with: after a cancel, the next render gets a new Engine (at the same
    // frame; cached tiles live in the cache, not in the Engine).
    void renew() {
        token_ = std::make_shared<CancelToken>();
        options_.cancel = token_;
        engine_ = std::make_unique<Engine>(graph_, options_);
    }

    // Runs `work` (which calls engine_) on a thread of its own, the GIL released. Every
    // kPollInterval this thread takes the GIL back to run Python's signal handlers and to pass
    // the latest progress to `progress`; an exception from either (KeyboardInterrupt for Ctrl-C)
    // cancels the render, waits for it to end (output files are removed by then) and propagates.
    template <class Work>
    void run(const py::object& progress, Work work) {
        if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
            throw py::type_error("progress must be a callable taking the fraction done (0 to 1), or None");
        const Busy busy(busy_);
        if (token_->cancelled()) renew();
        fraction_.store(-1, std::memory_order_relaxed);
        double reported = -1;
        auto report = [&] {  // with the GIL
            const double fraction = fraction_.load(std::memory_order_relaxed);
            if (progress.is_none() || fraction <= reported) return;
            reported = fraction;
            progress(fraction);
        };
        std::future<void> job;
        {
            py::gil_scoped_release released;
            job = std::async(std::launch::async, work);
            try {
                while (job.wait_for(kPollInterval) != std::future_status::ready) {
                    py::gil_scoped_acquire held;
                    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
                    report();
                }
            } catch (...) {
                token_->cancel();
                job.wait();  // `work` refers to the caller's frame: it ends before the error leaves
                throw;       // the render's own outcome (Cancelled, or done just now) is dropped
            }
        }
        job.get();
        report();  // the final 1
    }

    std::shared_ptr<const Graph> graph_;  // as given
    RenderOptions options_;               // as given, but for cancel, progress and the frame set
    std::shared_ptr<CancelToken> token_;
    std::atomic<double> fraction_{-1};  // the latest progress, stored by the engine's threads
    std::atomic<bool> busy_{false};
    std::unique_ptr<Engine> engine_;  // last: made from, and destroyed before, the members above
};

// Engine keyword arguments; none keeps the base options' value.
struct EngineArgs {
    std::optional<int> threads, tileSize;
    std::shared_ptr<Cache> cache;
    py::object camera;
    std::optional<int> frame;
    std::optional<long long> maxImagePixels;
    bool fileTimestamps = false;
};

std::unique_ptr<PyEngine> makeEngine(std::shared_ptr<const Graph> graph, RenderOptions options,
                                     const EngineArgs& args) {
    if (args.threads) {
        if (*args.threads < 0)
            throw py::value_error("threads must be 0 (all cores) or more, got " + std::to_string(*args.threads));
        options.threads = *args.threads;
    }
    if (args.tileSize) {
        if (*args.tileSize < 1)
            throw py::value_error("tile_size must be 1 or more, got " + std::to_string(*args.tileSize));
        options.tileSize = *args.tileSize;
    }
    if (args.cache) options.cache = args.cache;
    if (!args.camera.is_none()) options.settings.camera = toValue(args.camera, "camera");
    if (args.frame) options.settings.frame = *args.frame;
    if (args.maxImagePixels) {
        if (*args.maxImagePixels < 1) throw py::value_error("max_image_pixels must be 1 or more");
        options.maxImagePixels = *args.maxImagePixels;
    }
    options.settings.fileTimestamps = args.fileTimestamps;
    return std::make_unique<PyEngine>(std::move(graph), std::move(options));
}

size_t budgetBytes(double megabytes) {
    if (!(megabytes >= 0) || !std::isfinite(megabytes)) throw py::value_error("budget_mb must be 0 or more");
    return size_t(megabytes * 1024 * 1024);
}

constexpr const char* kEngineDoc = R"doc(Renders nodes of a Graph: lazily, in tiles, in parallel, cached.

    engine = filmcomp.Engine(graph, tile_size=64)
    image = engine.render("blur", region=(100, 60, 140, 100))
    image.pixels          # H x W x C float32 numpy array
    engine.stats["nodes"]["blur"]["tiles"]

Only the tiles a request needs, transitively, are computed; they stay in the cache (shared by
every Engine of the process unless `cache` says otherwise), so a second Engine on an edited graph
computes again only what is downstream of the edit. Renders release the GIL; Ctrl-C stops one
(KeyboardInterrupt) without leaving output files; Engine.cancel() from another thread makes it
raise filmcomp.Cancelled. An Engine renders one thing at a time: use one per thread.

Args:
    graph: the Graph to render (for a scene file: Scene.engine() applies its settings).
    threads: worker threads; 0 or None: all cores.
    tile_size: tile edge in pixels (default 128).
    cache: a filmcomp.Cache; None: filmcomp.Cache.process(), shared by every Engine.
    camera: the scene camera (dict, may be keyframed) for nodes that say camera: scene.
    frame: the frame of a shot to start at (default: the graph's own).
    max_image_pixels: largest data window of any node, in pixels (default 16384 * 16384).
    file_timestamps: whether written files carry the time they were written (default False:
        one graph gives byte-identical files).)doc";

}  // namespace

void bindEngine(py::module_& m) {
    py::class_<Cache, std::shared_ptr<Cache>>(m, "Cache", R"doc(Computed tiles kept between renders.

Engines given one Cache (by default the process's, Cache.process()) find each other's tiles
again: by the node's parameters, its inputs, the files it reads (path, size, modification time,
checked every render) and the tile size, so after an edit only what is downstream is computed.)doc")
        .def(py::init([](double budgetMb) { return std::make_shared<Cache>(budgetBytes(budgetMb)); }),
             "A cache keeping at most `budget_mb` MiB of tiles once no render needs them.", py::arg("budget_mb"))
        .def_static("process", [] { return Cache::process(); },
                    "The process-wide cache (1024 MiB) Engines use when not given one.")
        .def_property("budget_mb", [](const Cache& c) { return double(c.budgetBytes()) / (1024 * 1024); },
                      [](Cache& c, double budgetMb) { c.setBudgetBytes(budgetBytes(budgetMb)); },
                      "What it keeps once no render needs it, in MiB; lowering it evicts at once.")
        .def_property_readonly("held_bytes", &Cache::heldBytes, "Tile memory held now, in bytes.")
        .def("clear", &Cache::clear, "Drops every tile no running render holds.");

    py::class_<PyEngine>(m, "Engine", kEngineDoc)
        .def(py::init([](const GraphRef& graph, std::optional<int> threads, std::optional<int> tileSize,
                         std::shared_ptr<Cache> cache, py::object camera, std::optional<int> frame,
                         std::optional<long long> maxImagePixels, bool fileTimestamps) {
            return makeEngine(graph.graph, {},
                              {threads, tileSize, cache, camera, frame, maxImagePixels, fileTimestamps});
        }), py::arg("graph"), py::kw_only(), py::arg("threads") = py::none(), py::arg("tile_size") = py::none(),
             py::arg("cache") = py::none(), py::arg("camera") = py::none(), py::arg("frame") = py::none(),
             py::arg("max_image_pixels") = py::none(), py::arg("file_timestamps") = false)
        .def("render", &PyEngine::render, R"doc(Renders node `node` into memory and returns an Image.

Args:
    node: the id of any node of the graph.
    region: (x0, y0, x1, y1) to render, in pixels (y down, half-open); None: the node's whole
        data window. Pixels outside the data window are 0.
    progress: called now and then with the fraction done (0 to 1, increasing; 1 last when the
        render finishes), from this thread. An exception it raises stops the render and
        propagates.

Raises filmcomp.Error (naming the node and, for scenes, file:line:column) when the node does not
exist or fails; KeyboardInterrupt on Ctrl-C; filmcomp.Cancelled after Engine.cancel().)doc",
             py::arg("node"), py::arg("region") = py::none(), py::kw_only(), py::arg("progress") = py::none())
        .def("write", &PyEngine::write, R"doc(Renders the sink (Write) nodes and lets them write their files.

Args:
    outputs: a Write node's id or a list of them; None: every Write node of the graph.
    progress: as for render(); writing the files counts too.

Returns the paths of the files written. Each file is written under a temporary name and renamed
when complete: a failed or interrupted render leaves no partial file.)doc",
             py::arg("outputs") = py::none(), py::kw_only(), py::arg("progress") = py::none())
        .def("info", &PyEngine::info, R"doc(What node `node`'s image is (an ImageInfo), without computing pixels.

filmcomp.Error when there is no such node or it cannot say (a missing file, say).)doc", py::arg("node"))
        .def("set_frame", &PyEngine::setFrame, R"doc(Renders from now on are of frame `frame` of a shot.

Keyframes are resolved there and sequences read that frame's file; what does not depend on the
frame keeps its cached tiles.

    for f in scene.frames:
        engine.set_frame(f)
        engine.write())doc", py::arg("frame"))
        .def_property_readonly("frame", &PyEngine::frame, "The frame renders are of (an int), or None for a still.")
        .def_property_readonly("graph", [](const PyEngine& e) { return GraphRef{e.graph()}; },
                               "The Graph rendered, at the current frame.")
        .def_property_readonly("stats", &PyEngine::stats, R"doc(Statistics of the latest render, a dict:

    {"seconds": wall time, "cached_bytes": tile memory the cache keeps,
     "nodes": {id: {"tiles": tiles delivered, "skipped_tiles": of those passed through unchanged,
                    "seconds": CPU time in the node's code, all threads,
                    "notes": [why the node did little, ...],
                    "counts": {event: count, e.g. non-finite input values replaced}}}}

Every node of the graph is listed, needed or not.)doc")
        .def("cancel", &PyEngine::cancel, R"doc(Asks the render in progress (in another thread) to stop.

The render then raises filmcomp.Cancelled. Safe from any thread; does nothing when no render
runs.)doc")
        .def("__repr__", [](const PyEngine& e) {
            std::string repr = "<filmcomp.Engine of " + std::to_string(e.graph()->size()) + " nodes";
            if (e.frame()) repr += " at frame " + std::to_string(*e.frame());
            return repr + ">";
        });

    py::reinterpret_borrow<py::class_<Scene>>(m.attr("Scene"))
        .def("engine", [](const Scene& s, std::optional<GraphRef> graph, std::optional<int> threads,
                          std::optional<int> tileSize, std::shared_ptr<Cache> cache, py::object camera,
                          std::optional<int> frame, std::optional<long long> maxImagePixels, bool fileTimestamps) {
            RenderOptions base;
            base.threads = s.settings.threads;
            base.tileSize = s.settings.tileSize;
            base.maxImagePixels = s.settings.maxImagePixels;
            base.settings.camera = s.settings.camera;  // with its file:line:column for errors
            return makeEngine(graph ? graph->graph : s.graph, std::move(base),
                              {threads, tileSize, cache, camera, frame, maxImagePixels, fileTimestamps});
        }, R"doc(An Engine rendering the scene with its settings (tile_size, threads, max_image_pixels, camera).

Args:
    graph: a Graph to render instead of the scene's own, e.g. scene.graph.with_params(...).
    The others as Engine() takes; None keeps the scene's setting. Renders share the process
    cache (filmcomp.Cache.process()) unless `cache` is given: settings.cache_mb is the command
    line's.)doc",
             py::arg("graph") = py::none(), py::kw_only(), py::arg("threads") = py::none(),
             py::arg("tile_size") = py::none(), py::arg("cache") = py::none(), py::arg("camera") = py::none(),
             py::arg("frame") = py::none(), py::arg("max_image_pixels") = py::none(),
             py::arg("file_timestamps") = false);
}

}  // namespace filmcomp::python
