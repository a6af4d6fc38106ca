// Checks every registered node type gets from its ParamSpecs alone, so a new node has them for
// free: documented parameters, defaults that build and are what the node does when they are left
// out, parameters that all reach the cache identity, and renders independent of tiles and threads.
// A type that needs more than its required parameters to build, or a parameter whose other value
// cannot be derived from its spec, fails here by name until the tables below say what to use.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <filmcomp/graph.h>

#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

using namespace filmcomp;
using filmcomp::testing::isolatedOptions;
using filmcomp::testing::TempDir;
using ::testing::HasSubstr;

namespace {

constexpr const char* kNode = "n";  // the node under test

NodeDecl declOf(std::string id, std::string type, Value::Map params) {
    NodeDecl decl;
    decl.id = std::move(id);
    decl.type = std::move(type);
    decl.params = std::move(params);
    return decl;
}

Value::Map with(Value::Map params, const std::string& name, const Value& value) {
    for (auto& [key, v] : params)
        if (key == name) {
            v = value;
            return params;
        }
    params.emplace_back(name, value);
    return params;
}

const Value* find(const Value::Map& params, const std::string& name) {
    for (const auto& [key, v] : params)
        if (key == name) return &v;
    return nullptr;
}

bool allNumbers(const Value& v) {
    if (v.isNumber()) return true;
    if (!v.isList() || v.asList().empty()) return false;
    for (const Value& e : v.asList())
        if (!e.isNumber()) return false;
    return true;
}

bool inRange(const ParamSpec& spec, double d) { return (!spec.min || d >= *spec.min) && (!spec.max || d <= *spec.max); }

// Other values a parameter's spec suggests: the other choices, the other truth value, a number
// one step away inside the range, or every number of a numeric default one higher.
std::vector<Value> derivedValues(const ParamSpec& spec, const Value& reference) {
    std::vector<Value> out;
    switch (spec.kind) {
        case ParamKind::Enum:
            for (const std::string& c : spec.choices) out.emplace_back(c);
            break;
        case ParamKind::Bool:
            out = {Value(true), Value(false)};
            break;
        case ParamKind::Number:
        case ParamKind::Integer: {
            const double base = reference.isNumber() ? reference.asNumber() : spec.min.value_or(0);
            for (double d : {base + 1, base - 1})
                if (inRange(spec, d)) out.emplace_back(d);
            break;
        }
        default:
            if (!allNumbers(reference)) break;
            if (reference.isNumber()) {
                out.emplace_back(reference.asNumber() + 1);
            } else {
                Value::List more;
                for (const Value& e : reference.asList()) more.emplace_back(e.asNumber() + 1);
                out.emplace_back(more);
            }
    }
    return out;
}

class NodeTypeTest : public ::testing::TestWithParam<std::string> {
protected:
    NodeTypeTest() {
        auto pixel = [](int x, int y, int c) { return c == 3 ? 1.f : 0.25f * float(c + 1) + 0.01f * float(x ^ y); };
        filmcomp::testing::writeExr(plateFile_, 96, 80, {"R", "G", "B", "Z"}, pixel);
        filmcomp::testing::writeExr(otherFile_, 40, 30, {"R", "G", "B"}, pixel);
        std::ofstream(cccFile_) << "<ColorCorrectionCollection xmlns=\"urn:ASC:CDL:v1.2\">\n"
                                   "<ColorCorrection id=\"a\"><SOPNode><Slope>1.1 1 0.9</Slope><Offset>0 0 0</Offset>"
                                   "<Power>1 1 1</Power></SOPNode></ColorCorrection>\n"
                                   "<ColorCorrection id=\"b\"><SOPNode><Slope>1 1 1</Slope><Offset>0.1 0 0</Offset>"
                                   "<Power>1 1.2 1</Power></SOPNode></ColorCorrection>\n"
                                   "</ColorCorrectionCollection>\n";
    }

    const NodeType& type() const { return *NodeRegistry::builtin().find(GetParam()); }

    // What the node under test needs besides its required inputs, one entry per way it can be
    // used (the first is the plainest); {} for types whose required parameters are all inputs.
    std::vector<Value::Map> modes() const {
        const Value camera =
            Value::map({{"focal_length_mm", 50}, {"fstop", 2}, {"focus_distance", 0.3}, {"sensor_width_mm", 36}});
        const std::map<std::string, std::vector<Value::Map>> table{
            {"Read", {{{"file", plateFile_}}}},
            {"Write", {{{"file", dir_.file("out.exr")}}, {{"file", dir_.file("out.jpg")}}}},
            {"ColorSpace", {{{"to", "ACEScg"}}}},
            {"Crop", {{{"box", Value::List{5, 7, 60, 50}}}}},
            {"Shuffle", {{{"channels", Value::map({{"R", "G"}, {"G", "B"}, {"B", "R"}, {"A", 0.5}})}}}},
            {"Defocus",
             {{{"size", 9}},
              // Lens character: an anamorphic mirror lens's oval rings.
              {{"size", 11}, {"aperture", Value::map({{"blades", 0}, {"aspect", 1.5}, {"inner_radius", 0.4}})}},
              // Optical vignetting, whose cut stains are shared by the tiles of a render.
              {{"antialias", true}, {"aperture", Value::map({{"blades", 5}, {"cats_eye", 0.9}})},
               {"curve", Value::map({{"points", Value::List{Value::List{0.2, 0}, Value::List{0.4, 12}}}})}},
              // Anti-aliased stains blended between levels, on a depth ramp.
              {{"antialias", true},
               {"curve", Value::map({{"points", Value::List{Value::List{0.2, 0}, Value::List{0.4, 12}}}})}},
              {{"curve", Value::map({{"points", Value::List{Value::List{0.2, 0}, Value::List{0.4, 12}}}})}},
              // Stains swept along src's motion vectors (docs/defocus_motion.md).
              {{"vectors", "src"}, {"antialias", true},
               {"curve", Value::map({{"points", Value::List{Value::List{0.2, 0}, Value::List{0.4, 12}}}})}},
              {{"camera", camera}},
              // The focus and depth controls: a focus point, a range kept sharp, normalised depth
              // (src's Z is its G, 0.25 .. 2.6) and the focal plane setup.
              {{"camera", Value::map({{"focal_length_mm", 50}, {"fstop", 2}, {"sensor_width_mm", 36}})},
               {"focus_point", Value::List{20, 30}},
               {"depth_of_field", 0.1},
               {"depth_mode", "normalised"},
               {"near", 0.5},
               {"far", 3}},
              {{"camera", camera}, {"output", "focal_plane_setup"}}}},
            {"MotionBlur", {{{"length", 9}}, {{"length", 7}, {"angle", 30}}, {{"vectors", "src"}}}},
            {"Copy", {{{"channels", Value::List{"Z"}}}}},
            {"CDL", {{}, {{"file", cccFile_}}}},
            {"Reformat", {{{"format", "square_256"}}, {{"size", Value::List{40, 30}}}}},
        };
        auto it = table.find(type().name);
        std::vector<Value::Map> modes = it == table.end() ? std::vector<Value::Map>{{}} : it->second;
        // Types with mask and mix (withMaskAndMix) are also tried masked by the plate's two
        // alphas, half mixed, so the mechanism is held to every rule below for every op.
        if (hasParam("mask")) modes.push_back(with(with(modes.front(), "mask", "plate"), "mix", 0.5));
        return modes;
    }

    bool hasParam(const std::string& name) const {
        for (const ParamSpec& spec : type().params)
            if (spec.name == name) return true;
        return false;
    }

    // Other values of parameters whose spec suggests none (strings, maps, ...).
    std::vector<Value> alternatives(const std::string& param) const {
        const std::map<std::string, std::vector<Value>> table{
            {"Read.file", {otherFile_}},
            {"Read.colorspace", {"ACEScg"}},
            {"Write.file", {dir_.file("other.exr")}},
            {"Write.channels", {"rgba"}},
            {"Write.colorspace", {"ACEScg"}},
            {"Write.display", {"sRGB"}},
            {"Write.view", {"Raw"}},
            {"ColorSpace.from", {"ACEScg"}},
            {"ColorSpace.to", {"sRGB"}},
            {"OCIODisplay.display", {"sRGB"}},
            {"OCIODisplay.view", {"Raw"}},
            {"Crop.box", {Value(Value::List{0, 0, 40, 30})}},
            {"Shuffle.channels", {Value::map({{"R", "R"}, {"G", "G"}, {"B", "B"}})}},
            {"ToFilmSpace.curve", {Value::map({{"gamma", 1.8}})}},
            {"Defocus.aperture", {Value::map({{"blades", 5}})}},
            {"Defocus.depth_channel", {"G"}},
            {"Defocus.curve", {Value::map({{"points", Value::List{Value::List{0.2, 3}, Value::List{0.4, 6}}}})}},
            {"Defocus.camera", {"scene"}},
            {"Defocus.focus_point", {Value(Value::List{40, 10})}},
            {"Defocus.vector_channels", {Value(Value::List{"R", "G"})}},
            {"MotionBlur.vector_channels", {Value(Value::List{"R", "G"})}},
            {"MotionBlur.camera", {"scene"}},
            {"Flare.glow", {Value::map({{"size", 5}})}},
            {"Copy.channels", {Value(Value::List{"R"})}},
            {"Copy.to", {Value(Value::List{"depth"})}},
            {"ChannelMerge.a_channel", {"R"}},
            {"ChannelMerge.b_channel", {"G"}},
            {"ChannelMerge.output", {"matte"}},
            {"*.mask_channel", {"R"}},
            {"Grade.channels", {"rgba"}},
            {"Grade.blackpoint", {0.1}},
            {"Clamp.channels", {"rgb"}},
            {"Invert.channels", {"rgb"}},
            {"Premult.channels", {Value(Value::List{"R", "Z"})}},
            {"Premult.alpha", {"Z"}},
            {"Unpremult.channels", {Value(Value::List{"R", "Z"})}},
            {"Unpremult.alpha", {"Z"}},
            {"CDL.file", {cccFile_}},
            {"CDL.cccid", {"b"}},
            {"Transform.center", {Value(Value::List{10, 20})}},
            {"Reformat.size", {Value(Value::List{50, 20})}},
        };
        auto it = table.find(type().name + "." + param);
        if (it == table.end()) it = table.find("*." + param);  // a parameter every type of a kind has
        return it == table.end() ? std::vector<Value>{} : it->second;
    }

    // The node under test with `params`, its required inputs read from `src` (`film` for input
    // that must be in film space): `plate` has bright squares (Flare emits) and two alphas, `src`
    // adds depth Z > 0 and motion vectors u, v, `film` is src in film space. nullptr when the
    // graph does not build; an internal error (a node reading what it does not declare) fails.
    std::shared_ptr<const Graph> build(Value::Map params) const {
        for (const ParamSpec& spec : type().params)
            if (spec.kind == ParamKind::Input && spec.required && !find(params, spec.name))
                params.emplace_back(spec.name, type().name == "FromFilmSpace" ? "film" : "src");
        std::vector<NodeDecl> decls{
            declOf("plate", "Checkerboard",
                   {{"size", Value::List{96, 80}},
                    {"square", 7},
                    {"color_a", Value::List{0.1, 0.4, 2.5, 1}},
                    {"color_b", Value::List{3, 0.2, 0.05, 0.5}}}),
            declOf("src", "Shuffle",
                   {{"in", "plate"},
                    {"channels", Value::map({{"R", "R"}, {"G", "G"}, {"B", "B"}, {"A", "A"},
                                             {"Z", "G"}, {"u", "R"}, {"v", "B"}})}}),
            declOf("film", "ToFilmSpace", {{"in", "src"}}),
            declOf(kNode, type().name, std::move(params))};
        // An InMemory node's pixels are handed in by the program; no parameter can give them.
        if (type().name == "InMemory") decls.back().image = std::make_shared<const MemoryImage>(memoryImage());
        try {
            return Graph::build(std::move(decls));
        } catch (const Error& e) {
            EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("internal error"))) << type().name;
            return nullptr;
        }
    }

    // What the node makes: its pixels, or for a sink the bytes of the file it writes.
    static std::string output(const std::shared_ptr<const Graph>& graph, int threads = 0, int tileSize = 37) {
        Engine engine(graph, isolatedOptions(threads, tileSize));
        const Node& node = *graph->entry(size_t(graph->find(kNode))).node;
        if (node.isOutput()) {
            engine.renderOutputs({kNode});
            std::ifstream file(node.filesWritten().at(0), std::ios::binary);
            return std::string(std::istreambuf_iterator<char>(file), {});
        }
        const ImageBuffer pixels = engine.render(kNode);
        std::ostringstream layout;
        layout << pixels.box() << " x " << pixels.channels() << ": ";
        return layout.str() + std::string(reinterpret_cast<const char*>(pixels.data()), pixels.bytes());
    }

    static MemoryImage memoryImage() {
        MemoryImage image{ImageBuffer({3, 2, 90, 71}, 2), {"Y", "Z"}, {}, {}};
        for (size_t i = 0; i < image.pixels.pixelCount() * 2; ++i) image.pixels.data()[i] = 0.001f * float(i % 977);
        return image;
    }

    static uint64_t hash(const Graph& graph) { return graph.entry(size_t(graph.find(kNode))).hash; }

private:
    TempDir dir_;
    std::string plateFile_ = dir_.file("plate.exr");
    std::string otherFile_ = dir_.file("other.exr");
    std::string cccFile_ = dir_.file("grades.ccc");
};

TEST_P(NodeTypeTest, IsDocumented) {
    EXPECT_FALSE(type().doc.empty());
    for (const ParamSpec& spec : type().params) EXPECT_FALSE(spec.doc.empty()) << spec.name;
}

TEST_P(NodeTypeTest, BuildsWithItsDefaults) { EXPECT_TRUE(build(modes().front())); }

// A default the node does not really use (a second literal somewhere) shows as a difference
// between leaving the parameter out and giving it its default.
TEST_P(NodeTypeTest, DefaultsAreWhatTheNodeDoesWithoutThem) {
    for (const ParamSpec& spec : type().params) {
        if (spec.byDefault.isNull()) continue;
        bool compared = false;
        for (const Value::Map& mode : modes()) {
            if (find(mode, spec.name)) continue;
            const auto without = build(mode);
            const auto given = build(with(mode, spec.name, spec.byDefault));
            if (!without || !given) continue;
            EXPECT_TRUE(output(without) == output(given)) << spec.name << ": " << spec.byDefault.str();
            compared = true;
            break;
        }
        EXPECT_TRUE(compared) << spec.name << ": no mode builds with its default " << spec.byDefault.str();
    }
}

TEST_P(NodeTypeTest, EveryParameterChangesTheHash) {
    for (const ParamSpec& spec : type().params) {
        if (spec.kind == ParamKind::Input) continue;
        bool compared = false;
        for (const Value::Map& mode : modes()) {
            const Value* inMode = find(mode, spec.name);
            const Value reference = inMode ? *inMode : spec.byDefault;
            const auto base = build(reference.isNull() ? mode : with(mode, spec.name, reference));
            if (!base) continue;
            std::vector<Value> candidates = alternatives(spec.name);
            for (const Value& v : derivedValues(spec, reference)) candidates.push_back(v);
            for (const Value& other : candidates) {
                if (!reference.isNull() && other.canonical() == reference.canonical()) continue;
                const auto changed = build(with(mode, spec.name, other));
                if (!changed) continue;
                EXPECT_NE(hash(*base), hash(*changed)) << spec.name << ": " << reference.str() << " -> " << other.str();
                compared = true;
                break;
            }
            if (compared) break;
        }
        EXPECT_TRUE(compared) << type().name << "." << spec.name
                              << ": no other valid value; add one to alternatives() in tests/test_node_types.cpp";
    }
}

TEST_P(NodeTypeTest, RendersIdenticallyAcrossTilesAndThreads) {
    for (const Value::Map& mode : modes()) {
        const auto graph = build(mode);
        ASSERT_TRUE(graph) << Value::map(mode).str();
        const std::string reference = output(graph, 1, 128);
        for (int tileSize : {16, 37, 128})
            for (int threads : {1, 2})
                EXPECT_TRUE(output(graph, threads, tileSize) == reference)
                    << Value::map(mode).str() << ", tile " << tileSize << ", threads " << threads;
    }
}

std::vector<std::string> typeNames() {
    std::vector<std::string> names;
    for (const NodeType& t : NodeRegistry::builtin().types()) names.push_back(t.name);
    return names;
}

INSTANTIATE_TEST_SUITE_P(Registered, NodeTypeTest, ::testing::ValuesIn(typeNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// ---- NodeParams: a node type of an embedding program, in its own registry -----------------------

class Fill final : public Node {
public:
    explicit Fill(const NodeParams& p)
        : Node(p.decl()), value_(float(p.number(p.has("read") ? p.string("read") : "value"))) {}
    std::vector<std::string> inputSlots() const override { return {}; }
    ImageInfo info(const std::vector<const ImageInfo*>&) const override {
        return {{0, 0, 2, 2}, {0, 0, 2, 2}, {"Y"}, {}};
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        ImageBuffer& out = ctx.output();
        std::fill(out.data(), out.data() + out.pixelCount(), value_);
    }

private:
    float value_;
};

NodeRegistry fillRegistry() {
    NodeRegistry registry;
    registry.add({"Fill",
                  "One value everywhere.",
                  {ParamSpec::number("value", 0.5, "the value").range(0, 4),
                   ParamSpec::number("unset", {}, "no default"),
                   ParamSpec::string("read", {}, "the parameter the node reads instead of value (to test misuse)")},
                  [](const NodeParams& p) { return std::make_unique<Fill>(p); }});
    return registry;
}

std::string fillError(Value::Map params) {
    try {
        Graph::build({declOf("f", "Fill", std::move(params))}, fillRegistry());
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(NodeParams, DefaultsAndRangesComeFromTheSpec) {
    auto rendered = [](Value::Map params) {
        Engine engine(Graph::build({declOf("f", "Fill", std::move(params))}, fillRegistry()));
        return engine.render("f").pixel(1, 1)[0];
    };
    EXPECT_EQ(rendered({}), 0.5f);
    EXPECT_EQ(rendered({{"value", 3}}), 3.f);
    EXPECT_THAT(fillError({{"value", 5}}), HasSubstr("node 'f': 'value': must be from 0 to 4, got 5"));
}

TEST(NodeParams, ReadingWhatTheTypeDoesNotDeclareIsAnInternalError) {
    EXPECT_THAT(fillError({{"read", "undeclared"}}),
                HasSubstr("internal error: node type Fill reads parameter 'undeclared', which it does not declare"));
    EXPECT_THAT(fillError({{"read", "unset"}}), HasSubstr("internal error: node type Fill reads parameter 'unset', "
                                                          "which has no default, without checking that it was given"));
}

}  // namespace
