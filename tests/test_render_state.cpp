// Where render state lives: nodes never change, each render has its own plans, and tiles are
// shared through one cache by complete keys. So Engines may render one graph at once, an edit
// recomputes only what is downstream of it, a changed file or setting is never served stale, and
// a cancelled render stops and leaves nothing behind.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <filmcomp/graph.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

using namespace filmcomp;
using filmcomp::testing::isolatedOptions;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace fs = std::filesystem;

namespace {

// A plate with depth: colour varies per pixel, depth steps from near to far across the frame.
void writePlate(const std::string& path, float brightness = 1.0f) {
    writeExr(path, 160, 96, {"R", "G", "B", "Z"}, [brightness](int x, int y, int c) {
        if (c == 3) return 1.0f + float(x / 20);  // metres: 1..8
        const bool spot = (x / 9 + y / 7) % 5 == 0;
        return brightness * (spot ? 4.0f : 0.05f + 0.01f * float((x * 7 + y * 3 + c * 11) % 13));
    });
}

// The plate rewritten in place, with a time stamp that surely differs even on a file system
// keeping seconds only.
void rewritePlate(const std::string& path, float brightness) {
    writePlate(path, brightness);
    fs::last_write_time(path, fs::last_write_time(path) + std::chrono::seconds(2));
}

// A graph whose node "plate" reads `plate`.
GraphBuilder reading(const std::string& plate) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", Value(plate)}});
    return g;
}

// Read -> film space -> depth-driven Defocus -> back -> Grade: every kind of per-render state
// (Read's bands and colour transform, Defocus's stain bank and layers, the film curve).
std::string chainScene(const std::string& plate, double gain = 1.0) {
    return "filmcomp: 1\nnodes:\n"
           "  - {id: plate, type: Read, file: '" + plate + "'}\n"
           "  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}\n"
           "  - {id: blur, type: Defocus, in: film, curve: {points: [[1, 14], [4, 0], [8, 9]]}}\n"
           "  - {id: back, type: FromFilmSpace, in: blur}\n"
           "  - {id: grade, type: Grade, in: back, gain: " + std::to_string(gain) + "}\n";
}

TEST(RenderState, EnginesRenderOneGraphConcurrently) {
    TempDir dir;
    writePlate(dir.file("plate.exr"));
    const Scene scene = sceneFromText(chainScene(dir.file("plate.exr")));
    const ImageBuffer reference = Engine(scene.graph, isolatedOptions(1, 32)).render("grade");

    // Four at once: two sharing one cache (so they race on its entries too), two with their own;
    // each with several threads and another tile size, so their tiles interleave.
    const auto shared = std::make_shared<Cache>(size_t(1) << 30);
    constexpr int kEngines = 4;
    std::vector<ImageBuffer> results(kEngines);
    std::vector<std::string> failures(kEngines);
    std::vector<std::thread> threads;
    for (int i = 0; i < kEngines; ++i)
        threads.emplace_back([&, i] {
            try {
                RenderOptions o = isolatedOptions(2, i % 2 ? 32 : 24);
                if (i < 2) o.cache = shared;
                Engine engine(scene.graph, o);
                results[size_t(i)] = engine.render("grade");
            } catch (const std::exception& e) {
                failures[size_t(i)] = e.what();
            }
        });
    for (std::thread& t : threads) t.join();
    for (int i = 0; i < kEngines; ++i) {
        EXPECT_EQ(failures[size_t(i)], "") << "engine " << i;
        // Tiling never changes a bit, so every engine's image is the reference.
        EXPECT_TRUE(sameBits(results[size_t(i)], reference)) << "engine " << i;
    }
}

TEST(RenderState, AnEditRecomputesOnlyWhatIsDownstreamOfIt) {
    TempDir dir;
    writePlate(dir.file("plate.exr"));
    const auto cache = std::make_shared<Cache>(size_t(1) << 30);
    RenderOptions o = isolatedOptions(2, 32);
    o.cache = cache;
    // A new graph from the edited scene, as after `--set grade.gain=2` or a Python call.
    const Scene before = sceneFromText(chainScene(dir.file("plate.exr"), 1.0));
    const Scene after = sceneFromText(chainScene(dir.file("plate.exr"), 2.0));
    Engine first(before.graph, o);
    const ImageBuffer one = first.render("grade");
    EXPECT_GT(first.stats().nodes.at("blur").tiles, 0);

    Engine second(after.graph, o);
    const ImageBuffer two = second.render("grade");
    const RenderStats& st = second.stats();
    EXPECT_EQ(st.nodes.at("plate").tiles, 0);
    EXPECT_EQ(st.nodes.at("film").tiles, 0);
    EXPECT_EQ(st.nodes.at("blur").tiles, 0);
    EXPECT_EQ(st.nodes.at("back").tiles, 0);
    EXPECT_EQ(st.nodes.at("grade").tiles, 15);  // 160 x 96 in 32-px tiles
    // Unchanged upstream means no analysis either: Defocus's depth scan did not run.
    EXPECT_EQ(st.nodes.at("blur").seconds, 0.0);
    EXPECT_EQ(st.unreleasedTileUses, 0);
    EXPECT_FLOAT_EQ(two.pixel(40, 40)[0], 2 * one.pixel(40, 40)[0]);
}

TEST(RenderState, TheTileSizeIsPartOfTheKey) {
    const Scene scene = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [96, 64], square: 5}
  - {id: g, type: Grade, in: src, gain: 3}
)");
    RenderOptions o = isolatedOptions(1, 32);
    Engine(scene.graph, o).render("g");
    o.tileSize = 16;
    Engine engine(scene.graph, o);
    const ImageBuffer small = engine.render("g");
    // A 16-px tile (1, 0) is not the 32-px tile (1, 0): all 24 are computed.
    EXPECT_EQ(engine.stats().nodes.at("g").tiles, 24);
    EXPECT_TRUE(sameBits(small, Engine(scene.graph, isolatedOptions(1, 16)).render("g")));
}

TEST(RenderState, TheSettingsANodeReadsArePartOfItsKey) {
    const Scene scene = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [96, 64], square: 5}
  - {id: depth, type: Shuffle, in: src, channels: {Z: 3}}
  - {id: blur, type: Defocus, in: src, depth: depth, camera: scene}
)");
    RenderOptions o = isolatedOptions(2, 32);
    auto camera = [](double focus) {
        return Value::map({{"focal_length_mm", Value(50.0)},
                           {"fstop", Value(2.0)},
                           {"focus_distance", Value(focus)},
                           {"sensor_width_mm", Value(36.0)}});
    };
    o.settings.camera = camera(3.0);  // the plane at 3 m is in focus: nothing to blur
    Engine sharp(scene.graph, o);
    const ImageBuffer inFocus = sharp.render("blur");
    o.settings.camera = camera(1.0);
    Engine soft(scene.graph, o);
    const ImageBuffer outOfFocus = soft.render("blur");
    EXPECT_EQ(soft.stats().nodes.at("blur").tiles, 6);
    EXPECT_EQ(soft.stats().nodes.at("src").tiles, 0);  // reads no setting: served from the cache
    EXPECT_FALSE(sameBits(inFocus, outOfFocus));
    // Same settings again: the same tiles.
    Engine again(scene.graph, o);
    EXPECT_TRUE(sameBits(again.render("blur"), outOfFocus));
    EXPECT_EQ(again.stats().nodes.at("blur").tiles, 0);
}

// A file rewritten under a long-lived Engine (a viewer's, a Python session's) is read again.
TEST(RenderState, AChangedFileIsNeverServedFromTilesMadeBefore) {
    TempDir dir;
    const std::string plate = dir.file("plate.exr");
    writePlate(plate, 1.0f);
    GraphBuilder g = reading(plate);
    g.add("g", "Grade", {{"in", Value("plate")}, {"gain", Value(2.0)}});
    Engine engine(g.build(), isolatedOptions(2, 32));
    const ImageBuffer before = engine.render("g");
    EXPECT_EQ(engine.render("g").box(), before.box());
    EXPECT_EQ(engine.stats().nodes.at("plate").tiles, 0);  // unchanged: from the cache

    rewritePlate(plate, 0.5f);  // same size
    const ImageBuffer after = engine.render("g");
    EXPECT_EQ(engine.stats().nodes.at("plate").tiles, 15);
    EXPECT_FLOAT_EQ(after.pixel(3, 5)[1], 0.5f * before.pixel(3, 5)[1]);
}

// Read decodes a band of rows per tile row and drops it once every pixel was delivered. A region
// render delivers only part of a band: what is left goes with the render's plan, instead of
// staying with the node (outside the cache budget, and stale once the file changes).
TEST(RenderState, ARegionRenderLeavesNoDecodedBandBehind) {
    TempDir dir;
    const std::string plate = dir.file("plate.exr");
    writePlate(plate, 1.0f);
    const auto graph = reading(plate).build();
    const Box2i corner{0, 0, 20, 20};  // one tile of a band of five
    Engine(graph, isolatedOptions(1, 32)).render("plate", corner);

    rewritePlate(plate, 0.25f);
    const Box2i next{40, 0, 60, 20};  // another tile of the same band
    const ImageBuffer after = Engine(graph, isolatedOptions(1, 32)).render("plate", next);
    const ImageBuffer expected = Engine(reading(plate).build(), isolatedOptions(1, 128)).render("plate", next);
    EXPECT_TRUE(sameBits(after, expected));
}

std::string writeScene(const std::string& out) {
    return "filmcomp: 1\nnodes:\n"
           "  - {id: src, type: Checkerboard, size: [640, 480], square: 7}\n"
           "  - {id: film, type: ToFilmSpace, in: src}\n"
           "  - {id: blur, type: Defocus, in: film, size: 31}\n"
           "  - {id: back, type: FromFilmSpace, in: blur}\n"
           "  - {id: out, type: Write, in: back, file: '" + out + "'}\n";
}

std::vector<std::string> filesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
    return names;
}

TEST(RenderState, ACancelledRenderThrowsCancelledAndWritesNothing) {
    TempDir dir;
    const Scene scene = sceneFromText(writeScene(dir.file("out.exr")));
    RenderOptions o = isolatedOptions(2, 32);
    auto token = std::make_shared<CancelToken>();
    o.cancel = token;
    // Cancelled once a tenth of the tiles are done: the rest are never computed.
    o.progress = [&](double done) {
        if (done >= 0.1) token->cancel();
    };
    Engine engine(scene.graph, o);
    EXPECT_THROW(engine.renderOutputs(), Cancelled);
    EXPECT_LT(engine.stats().nodes.at("blur").tiles, 300);  // of 15 x 20
    EXPECT_TRUE(filesIn(dir.path()).empty());

    // The cache is sound after it: a render that is not cancelled finishes, bit-exact.
    RenderOptions plain = o;
    plain.cancel = nullptr;
    plain.progress = nullptr;
    Engine resumed(scene.graph, plain);
    resumed.renderOutputs();
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"out.exr"});
    EXPECT_EQ(resumed.stats().unreleasedTileUses, 0);
    EXPECT_TRUE(sameBits(Engine(scene.graph, plain).render("back"),
                         Engine(scene.graph, isolatedOptions(1, 128)).render("back")));
}

TEST(RenderState, ATokenCancelledBeforehandComputesNoTile) {
    const Scene scene = sceneFromText(writeScene("/nonexistent/never-written.exr"));
    RenderOptions o = isolatedOptions(1, 32);
    auto token = std::make_shared<CancelToken>();
    token->cancel();
    o.cancel = token;
    Engine engine(scene.graph, o);
    EXPECT_THROW(engine.render("back"), Cancelled);
    for (const auto& [id, st] : engine.stats().nodes) EXPECT_EQ(st.tiles, 0) << id;
}

}  // namespace

namespace {

// Tiles of a sharp region are their input (identityInput) only where every value is known
// finite: a non-finite value made after ToFilmSpace (here by a Grade overflowing film space) is
// replaced and counted as in a tile a blur reaches, so the tiling cannot change a bit.
TEST(RenderState, IdentityTilesNeverKeepNonFiniteValues) {
    TempDir dir;
    writeExr(dir.file("plate.exr"), 160, 96, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return x < 40 ? 1.0f : 4.0f;  // the left quarter blurs, the rest is sharp
        return x == 100 && y == 50 ? 1e25f : 0.2f + 0.01f * float((x + 2 * y + c) % 7);
    });
    const Scene scene = sceneFromText("filmcomp: 1\nnodes:\n"
                                      "  - {id: plate, type: Read, file: '" + dir.file("plate.exr") + "'}\n"
                                      "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                      "  - {id: hot, type: Grade, in: film, gain: 1e10}\n"
                                      "  - {id: blur, type: Defocus, in: hot, curve: {points: [[1, 20], [4, 0]]}}\n");
    ImageBuffer reference;
    for (int tile : {16, 37, 128}) {
        Engine engine(scene.graph, isolatedOptions(2, tile));
        const ImageBuffer out = engine.render("blur");
        EXPECT_TRUE(std::isfinite(out.pixel(100, 50)[0])) << "tile size " << tile;
        EXPECT_FALSE(engine.stats().nodes.at("blur").counts.empty()) << "tile size " << tile;
        if (tile == 16) reference = out;
        else EXPECT_TRUE(sameBits(out, reference)) << "tile size " << tile;
    }
}

// A tile the demand pass expanded but another request computed (here the nested request of
// Defocus's depth scan computes `withZ`, which Merge also reads directly) never uses the pins
// counted for computing it: they are given back as soon as its last use is done.
TEST(RenderState, PinsForATileComputedElsewhereAreGivenBack) {
    const Scene scene = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [160, 96], square: 6}
  - {id: withZ, type: Shuffle, in: src, channels: {R: R, G: G, B: B, A: A, Z: 2}}
  - {id: blur, type: Defocus, in: withZ, curve: {points: [[1, 0], [3, 9]]}}
  - {id: both, type: Merge, in: blur, b: withZ, operation: plus}
)");
    Engine engine(scene.graph, isolatedOptions(2, 32));
    engine.render("both");
    EXPECT_EQ(engine.stats().unreleasedTileUses, 0);
    EXPECT_EQ(engine.stats().nodes.at("withZ").tiles, 15);
}

// The aperture image is decoded when the graph is built: a graph built before the file changed
// must not leave tiles that a graph built after it finds.
TEST(RenderState, AnApertureImageChangedAfterBuildingIsNotServedToANewGraph) {
    TempDir dir;
    const std::string mask = dir.file("mask.exr");
    auto writeMask = [&](int radius) {
        writeExr(mask, 15, 15, {"Y"}, [radius](int x, int y, int) {
            return std::abs(x - 7) <= radius && std::abs(y - 7) <= radius ? 1.0f : 0.0f;
        });
    };
    writeMask(7);
    const std::string yaml = "filmcomp: 1\nnodes:\n"
                             "  - {id: src, type: Checkerboard, size: [96, 64], square: 11}\n"
                             "  - {id: blur, type: Defocus, in: src, size: 15, aperture: {image: '" + mask + "'}}\n";
    const auto cache = std::make_shared<Cache>(size_t(1) << 30);
    RenderOptions o = isolatedOptions(2, 32);
    o.cache = cache;
    const Scene before = sceneFromText(yaml);
    writeMask(3);
    fs::last_write_time(mask, fs::last_write_time(mask) + std::chrono::seconds(2));
    Engine(before.graph, o).render("blur");  // the old square, under the new file's version
    const Scene after = sceneFromText(yaml);
    const ImageBuffer got = Engine(after.graph, o).render("blur");
    EXPECT_TRUE(sameBits(got, Engine(after.graph, isolatedOptions(2, 32)).render("blur")));
}

}  // namespace
