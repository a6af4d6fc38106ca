#pragma once
// The node contract. A node says *what* an image is (info, which input pixels a tile needs, how a
// tile is computed); the engine alone decides order, threads and caching (Halide's split). Nodes
// never see tiles of other nodes except through the contexts below.
#include <filmcomp/api.h>
#include <filmcomp/error.h>
#include <filmcomp/frames.h>
#include <filmcomp/image.h>
#include <filmcomp/value.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace filmcomp {

enum class ParamKind { Number, Integer, Bool, String, Enum, List, Map, Input, Any };

// One parameter of a node type, declared once: the graph checks declarations against it,
// NodeParams takes defaults and ranges from it and `filmcomp nodes` prints it. Built by the
// factories below and refined in place, e.g.
//   ParamSpec::integer("levels", 256, "number of precomputed stains").range(2, 4096)
struct FILMCOMP_API ParamSpec {
    std::string name;
    ParamKind kind = ParamKind::Any;
    std::string doc;
    Value byDefault;          // the value when not given; null = no fixed default
    std::string defaultNote;  // a default no Value can say, in words (e.g. "the frame's largest")
    bool required = false;
    std::vector<std::string> choices;  // for ParamKind::Enum
    std::optional<double> min, max;    // for Number and Integer: inclusive bounds, absent = open
    std::string unit;                  // of the bounds, e.g. "px"

    static ParamSpec input(std::string name, std::string doc);  // a node id that must be given
    static ParamSpec optionalInput(std::string name, std::string doc);
    static ParamSpec number(std::string name, Value byDefault, std::string doc);
    static ParamSpec integer(std::string name, Value byDefault, std::string doc);
    static ParamSpec boolean(std::string name, bool byDefault, std::string doc);
    static ParamSpec string(std::string name, Value byDefault, std::string doc);
    static ParamSpec choice(std::string name, std::vector<std::string> choices, std::string byDefault,
                            std::string doc);
    static ParamSpec list(std::string name, Value byDefault, std::string doc);
    static ParamSpec map(std::string name, Value byDefault, std::string doc);
    static ParamSpec any(std::string name, Value byDefault, std::string doc);

    ParamSpec& require();
    ParamSpec& range(double least, double most, std::string unitName = "");
    ParamSpec& atLeast(double least, std::string unitName = "");
    ParamSpec& note(std::string text);  // sets defaultNote

    std::string rangeText() const;  // "from 0 to 2048 px", "at least 1", ...; "" without bounds
};

// Everything a node is constructed from: its declaration plus where relative paths resolve.
struct FILMCOMP_API NodeDecl {
    std::string id;
    std::string type;
    Value::Map params;
    SourceLocation where;
    std::string baseDir;  // folder that relative file paths are relative to ("" = current dir)
    // The frame of a shot this declaration is built for (keyframed values are resolved and
    // frame-numbered files named at it); none for a still.
    std::optional<int> frame;
    // What a Read of a frame-numbered file does when the frame's file is missing.
    MissingFrames missingFrames = MissingFrames::Error;
    // The pixels of an InMemory node, handed in by the embedding program (no scene file can
    // say them). Shared, never changed: graphs rebuilt from this declaration share the pixels.
    std::shared_ptr<const MemoryImage> image;
};

// A declaration read against its node type's parameters. The typed getters return the value
// given or the spec's default, range-checked; errors point at the offending value. Reading a
// parameter the type does not declare, or one without a default that is not given (check
// has() first), is a programming error: std::logic_error.
class FILMCOMP_API NodeParams {
public:
    NodeParams(const NodeDecl& decl, const std::vector<ParamSpec>& specs) : decl_(decl), specs_(specs) {}
    // The declaration alone, for code outside the node (the graph, the CLI): what was written
    // (find, has, where, path), no typed reads.
    explicit NodeParams(const NodeDecl& decl);

    const NodeDecl& decl() const { return decl_; }
    const Value* find(const std::string& name) const;  // as written; nullptr when absent
    bool has(const std::string& name) const { return find(name) != nullptr; }
    const Value& value(const std::string& name) const;  // as written, else the default (maybe null)
    // Key `key` of map parameter `name`: as written, else the default map's; nullptr when neither
    // has it. So a map given in part keeps the defaults of the keys it leaves out.
    const Value* mapKey(const std::string& name, const std::string& key) const;
    double number(const std::string& name) const;
    int integer(const std::string& name) const;
    bool boolean(const std::string& name) const;
    std::string string(const std::string& name) const;  // also an Enum's choice
    std::vector<double> numbers(const std::string& name) const;
    // A required file path, resolved: relative to the scene's folder (to the current one when
    // given on the command line), a frame pattern replaced by the declaration's frame (an error
    // without one).
    std::string path(const std::string& name) const;
    std::string pathPattern(const std::string& name) const;  // path() before the frame is put in
    SourceLocation where(const std::string& name) const;  // the value's location, else the node's
    [[noreturn]] void fail(const std::string& name, const std::string& message) const;

    // Runs `read()` and re-throws its Error as pointing at parameter `name`, so that messages of
    // helpers that know nothing of scene files still carry the file:line:column.
    template <typename Read>
    auto at(const std::string& name, Read&& read) const -> decltype(read()) {
        try {
            return read();
        } catch (const Error& e) {
            fail(name, e.message());
        }
    }

private:
    const ParamSpec& spec(const std::string& name) const;
    const Value& given(const std::string& name) const;  // value(), which must not be null
    double inRange(const std::string& name, double d) const;
    std::string text(const std::string& name, const Value& v) const;  // a string, or a number's digits
    const NodeDecl& decl_;
    const std::vector<ParamSpec>& specs_;
};

// Per-render facts nodes may consult, e.g. the physical camera declared once in the scene.
struct FILMCOMP_API RenderSettings {
    Value camera;  // settings.camera of the scene (a map) resolved at `frame`, or null
    std::optional<int> frame;  // the frame of a shot being rendered; none for a still
    // Outputs carry the time they were written (EXR capDate, TIFF DateTime). Off by default, so
    // one scene gives byte-identical files (`filmcomp render --timestamp` turns it on).
    bool fileTimestamps = false;
};

class FILMCOMP_API PrepareContext {
public:
    virtual ~PrepareContext() = default;
    virtual bool hasInput(size_t slot) const = 0;
    virtual const ImageInfo& inputInfo(size_t slot) const = 0;
    virtual const ImageInfo& outputInfo() const = 0;
    virtual const RenderSettings& settings() const = 0;
    // Pixels of an input over `region` (zeros outside its data window), computed through the
    // engine like any other request. For whole-image analysis such as a depth range.
    virtual ImageBuffer input(size_t slot, const Box2i& region) = 0;
    // A line for `--stats` and `render -v`, e.g. why the node has nothing to do in this render.
    virtual void note(const std::string& text) = 0;
    // Throws Cancelled once the render was asked to stop: long analyses call it now and then.
    virtual void checkCancelled() const = 0;
};

class FILMCOMP_API TileContext {
public:
    virtual ~TileContext() = default;
    virtual const Box2i& tile() const = 0;  // the output box to fill (within the data window)
    virtual bool hasInput(size_t slot) const = 0;
    virtual const ImageInfo& inputInfo(size_t slot) const = 0;
    virtual const ImageInfo& outputInfo() const = 0;
    // Input pixels over `region`, which must lie within inputRegion(slot, tile()).
    virtual ImageBuffer input(size_t slot, const Box2i& region) = 0;
    // Input pixels over tile(), as input(slot, tile()) gives them, but without a copy where the
    // input is cut on this node's grid: its cached tile itself, read-only. Valid while the
    // context lives. Pointwise nodes read their input this way.
    virtual const ImageBuffer& inputTile(size_t slot) = 0;
    // The output buffer (tile() x output channels, zero-filled on first call).
    virtual ImageBuffer& output() = 0;
    // Deliver the input's tile unchanged instead of computing: counted as a skipped tile. Needs the
    // same channels and data window as the input.
    virtual void forwardInput(size_t slot) = 0;
    // Adds n to a per-render counter of this node (e.g. "non-finite input values replaced"); the
    // totals appear in the render's statistics and the CLI warns about them.
    virtual void count(const std::string& event, long long n) = 0;
    // Throws Cancelled once the render was asked to stop: tiles that take long call it now and then.
    virtual void checkCancelled() const = 0;
};

// What a sink sees while it writes the image it was handed.
class FILMCOMP_API OutputContext {
public:
    virtual ~OutputContext() = default;
    virtual const ImageInfo& info() const = 0;  // the image's (the sink's input's)
    // Whether the render was asked to stop: for writers that can abandon a file midway.
    virtual bool cancelled() const = 0;
    // How much of the file is written (0..1), for the render's progress; from the thread calling
    // writeOutput(), as often as the writer likes (a value not above the last is one comparison).
    // The write counts as complete once writeOutput() returns, whatever was reported.
    virtual void progress(double fraction) const = 0;
    // For sinks that stream (Node::streamsOutput()): the image's rows [y0, y1) over its data
    // window's columns, computed now (rows outside the data window are 0). Ask top to bottom:
    // rows above those asked for last are gone, and asking for them is std::logic_error. So a
    // sink holds a band, not a frame, and writes it while the engine computes no other.
    virtual ImageBuffer rows(int y0, int y1) const = 0;
};

// What a node works out for one render before any of its tiles (a stain bank, a colour
// transform, which channels to touch): made by prepare(), then only read, by every thread of
// that render. Nodes themselves never change after construction, so any number of renders of
// one graph may run at once, each with its own plans.
struct FILMCOMP_API Plan {
    virtual ~Plan() = default;
};
using PlanPtr = std::shared_ptr<const Plan>;

// A node's own plan type from the Plan the engine hands back to it.
template <class P>
const P& planAs(const Plan& plan) {
    const P* own = dynamic_cast<const P*>(&plan);
    if (!own) throw Error("internal: a node was handed a plan of another type");
    return *own;
}

class FILMCOMP_API Node {
public:
    explicit Node(const NodeDecl& decl) : id_(decl.id), type_(decl.type), where_(decl.where) {}
    virtual ~Node() = default;
    Node(const Node&) = delete;
    Node& operator=(const Node&) = delete;

    const std::string& id() const { return id_; }
    const std::string& type() const { return type_; }
    const SourceLocation& where() const { return where_; }

    // Names of the parameters that hold input node ids, in slot order (e.g. {"in", "b"}).
    virtual std::vector<std::string> inputSlots() const { return {"in"}; }
    // Slots that may stay unconnected.
    virtual bool inputOptional(size_t /*slot*/) const { return false; }

    // Region of definition and channels, from the inputs' (nullptr for unconnected slots).
    virtual ImageInfo info(const std::vector<const ImageInfo*>& inputs) const = 0;
    // What, besides its parameters and inputs, this node's pixels depend on in a render: the
    // settings it reads, the identity of the files it reads. Part of its tiles' cache key, so a
    // changed file or setting is never served from tiles made before.
    virtual std::string renderIdentity(const RenderSettings& /*settings*/) const { return {}; }
    // Once per render that computes any of this node's tiles, before the first: whole-image
    // analysis, settled into the plan the render hands to inputRegion() and compute(). Null
    // (the default) stands for an empty plan.
    virtual PlanPtr prepare(PrepareContext& /*ctx*/) const { return nullptr; }
    // Input region needed to compute `outputTile`; the default reads the same box (OpenFX's
    // "region of interest is the requested region"). Scatter nodes pad by their reach.
    virtual Box2i inputRegion(size_t /*slot*/, const Box2i& outputTile, const Plan& /*plan*/) const {
        return outputTile;
    }
    // OpenFX's isIdentity, asked before any input is fetched: the input slot whose tile this
    // tile is unchanged (same channels and data window), or -1 to compute it. Such a tile pulls
    // only that input tile, not the whole inputRegion().
    virtual int identityInput(const Box2i& /*tile*/, const Plan& /*plan*/) const { return -1; }
    virtual void compute(TileContext& ctx, const Plan& plan) const = 0;
    // The edge of this node's tiles in a render whose tiles have edge `renderTileSize`: the
    // engine cuts each node's image on a grid of its own. Output never depends on it (every
    // node gives the same bits at any tile size); a node whose cost per tile has a large fixed
    // part asks for bigger tiles (a scatter handles every source within its reach of a tile,
    // once per tile it reaches). Values below 1 mean renderTileSize.
    virtual int tileSize(int renderTileSize) const { return renderTileSize; }

    // Files this node reads and writes, as resolved paths. The graph refuses two nodes writing one
    // file and a node writing a file the graph reads; the CLI refuses --stats onto any of them.
    virtual std::vector<std::string> filesRead() const { return {}; }
    virtual std::vector<std::string> filesWritten() const { return {}; }

    // Sinks: unless the sink streams (below, as Write does), the engine assembles the input's
    // whole data window and hands it over (by value: a sink may convert it in place instead of
    // holding a second frame).
    virtual bool isOutput() const { return false; }
    virtual void writeOutput(ImageBuffer /*image*/, const Plan& /*plan*/, const OutputContext& /*ctx*/) const {}
    // A sink that pulls its image band by band with OutputContext::rows() (Write): the engine
    // then hands writeOutput() an empty image instead of assembling the whole data window.
    virtual bool streamsOutput() const { return false; }

    [[noreturn]] void fail(const std::string& message) const { throw Error(message, where_, id_); }

private:
    std::string id_;
    std::string type_;
    SourceLocation where_;
};

struct FILMCOMP_API NodeType {
    std::string name;
    std::string doc;
    std::vector<ParamSpec> params;  // every key the node accepts besides id/type
    // Called by Graph::build with the declaration, checked against `params` and read through them.
    std::function<std::unique_ptr<Node>(const NodeParams&)> create;
};

// `type` with Nuke's mask and mix: the parameters `mask` (a node id), `mask_channel` ("A"),
// `invert_mask` and `mix` (0..1) are added, and a declaration that uses them builds the op wrapped
// in a node computing lerp(from, op, mix * mask) per pixel, where `from` is the op's input slot
// named `fromSlot` ("in" for most ops; Merge dissolves from its background "b"). One mechanism
// for every op, so no node implements masking itself; without a mask and at mix 1 the op is
// built unwrapped. The op's input and output are mixed as they are: a film-space op mixes film
// space.
FILMCOMP_API NodeType withMaskAndMix(NodeType type, std::string fromSlot);

// The catalogue of node types. The built-in ones are listed in nodes/registry.cpp; embedding
// programs may add their own before building graphs.
class FILMCOMP_API NodeRegistry {
public:
    static NodeRegistry& builtin();
    void add(NodeType type);
    const NodeType* find(const std::string& name) const;
    const std::vector<NodeType>& types() const { return types_; }

private:
    std::vector<NodeType> types_;
};

}  // namespace filmcomp
