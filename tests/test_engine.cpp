// Laziness, exactly-once evaluation, caching and thread/tile invariance, checked by counters.
#include "tests/test_util.h"

#include <filmcomp/graph.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <atomic>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;

namespace {

const char* kTwoBranches = R"(filmcomp: 1
nodes:
  - {id: plate, type: Checkerboard, size: [256, 192], square: 16}
  - {id: left, type: Grade, in: plate, gain: 2}
  - {id: other, type: Checkerboard, size: [256, 192], square: 8}
  - {id: right, type: Grade, in: other, gain: 0.5}
)";

TEST(Engine, UnrequestedBranchComputesNothing) {
    Scene s = sceneFromText(kTwoBranches);
    RenderOptions o;
    o.tileSize = 64;
    Engine engine(s.graph, o);
    engine.render("left");
    const RenderStats& st = engine.stats();
    EXPECT_EQ(st.nodes.at("left").tiles, 4 * 3);
    EXPECT_EQ(st.nodes.at("plate").tiles, 4 * 3);
    EXPECT_EQ(st.nodes.at("other").tiles, 0);
    EXPECT_EQ(st.nodes.at("right").tiles, 0);
}

TEST(Engine, RegionRequestComputesOnlyTilesUnderIt) {
    Scene s = sceneFromText(kTwoBranches);
    RenderOptions o;
    o.tileSize = 64;
    Engine engine(s.graph, o);
    ImageBuffer part = engine.render("left", Box2i{70, 10, 120, 60});  // inside tile (1, 0)
    EXPECT_EQ(engine.stats().nodes.at("left").tiles, 1);
    EXPECT_EQ(engine.stats().nodes.at("plate").tiles, 1);
    EXPECT_EQ(part.box(), (Box2i{70, 10, 120, 60}));
    // The same pixels as the full render.
    ImageBuffer full = renderNode(s, "left", 0, 64);
    for (int y = 10; y < 60; ++y)
        for (int x = 70; x < 120; ++x)
            for (int c = 0; c < 4; ++c) ASSERT_EQ(part.pixel(x, y)[c], full.pixel(x, y)[c]);
}

TEST(Engine, SharedUpstreamIsComputedOnce) {
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [200, 100], square: 10}
  - {id: a, type: Grade, in: src, gain: 2}
  - {id: b, type: Grade, in: src, offset: 0.1}
  - {id: m, type: Merge, in: a, b: b, operation: plus}
)");
    RenderOptions o;
    o.tileSize = 32;
    o.threads = 2;
    Engine engine(s.graph, o);
    engine.render("m");
    const long long tiles = 7 * 4;  // ceil(200/32) x ceil(100/32)
    EXPECT_EQ(engine.stats().nodes.at("src").tiles, tiles);
    EXPECT_EQ(engine.stats().nodes.at("a").tiles, tiles);
    EXPECT_EQ(engine.stats().nodes.at("m").tiles, tiles);
}

TEST(Engine, SecondRenderIsServedFromCache) {
    Scene s = sceneFromText(kTwoBranches);
    Engine engine(s.graph);
    ImageBuffer first = engine.render("left");
    ImageBuffer second = engine.render("left");
    EXPECT_EQ(engine.stats().nodes.at("left").tiles, 0);
    EXPECT_EQ(engine.stats().nodes.at("plate").tiles, 0);
    EXPECT_TRUE(sameBits(first, second));
}

TEST(Engine, ZeroBudgetStillComputesEachTileOnceWithinARender) {
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [128, 128], square: 10}
  - {id: a, type: Grade, in: src, gain: 2}
  - {id: m, type: Merge, in: a, b: src}
)");
    RenderOptions o;
    o.tileSize = 32;
    o.cache = std::make_shared<Cache>(0);
    Engine engine(s.graph, o);
    engine.render("m");
    EXPECT_EQ(engine.stats().nodes.at("src").tiles, 16);
    engine.render("m");  // nothing was kept, so everything is computed again, once
    EXPECT_EQ(engine.stats().nodes.at("src").tiles, 16);
}

TEST(Engine, ThreadAndTileSizeInvariance) {
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [300, 170], square: 7, color_a: [0.1, 0.2, 0.3], color_b: [2, 1, 0.5, 0.5]}
  - {id: g, type: Grade, in: src, gain: [1.1, 0.9, 1.3], gamma: 2.2}
  - {id: c, type: Crop, in: g, box: [13, 5, 290, 160]}
  - {id: bg, type: Constant, size: [300, 170], color: [0.05, 0.1, 0.2, 1]}
  - {id: m, type: Merge, in: c, b: bg}
)");
    const ImageBuffer reference = renderNode(s, "m", 1, 128);
    for (int threads : {1, 2, 8})
        for (int tile : {16, 64, 128}) EXPECT_TRUE(sameBits(reference, renderNode(s, "m", threads, tile))) << threads << " " << tile;
}

TEST(Engine, GraphBuiltInCodeWithoutYaml) {
    GraphBuilder g;
    g.add("bg", "Constant", {{"size", Value(Value::List{Value(8), Value(4)})}, {"color", Value(Value::List{0.5, 0.25, 0.125})}});
    g.add("x2", "Grade", {{"in", Value("bg")}, {"gain", Value(2.0)}});
    Engine engine(g.build());
    ImageBuffer img = engine.render("x2");
    EXPECT_EQ(img.box(), (Box2i{0, 0, 8, 4}));
    EXPECT_FLOAT_EQ(img.pixel(3, 2)[0], 1.0f);
    EXPECT_FLOAT_EQ(img.pixel(3, 2)[2], 0.25f);
    EXPECT_FLOAT_EQ(img.pixel(3, 2)[3], 1.0f);
}

TEST(Engine, NodeErrorsNameTheNode) {
    GraphBuilder g;
    g.add("bg", "Constant");
    g.add("sh", "Shuffle", {{"in", Value("bg")}, {"channels", Value::map({{"R", Value("Q")}})}});
    Engine engine(g.build());
    try {
        engine.render("sh");
        FAIL();
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), ::testing::HasSubstr("node 'sh': channel 'R': the input has no channel 'Q'"));
    }
}

// A chain of `length` Grades on a small Constant.
std::shared_ptr<const Graph> gradeChain(int length) {
    GraphBuilder g;
    g.add("n0", "Constant", {{"size", Value(Value::List{40, 24})}, {"color", Value(Value::List{0.25, 0.5, 1.0})}});
    for (int i = 1; i <= length; ++i)
        g.add("n" + std::to_string(i), "Grade", {{"in", Value("n" + std::to_string(i - 1))}, {"gain", Value(1.0)}});
    return g.build();
}

TEST(Engine, ChainsDeeperThanAnyStackRender) {
    // Tiles are computed by recursion; without checkpoints 3000 nodes overflowed an 8 MB stack
    // (the CLI's robustness suite renders 100000).
    for (int threads : {1, 2}) {
        Engine engine(gradeChain(5000), filmcomp::testing::isolatedOptions(threads, 16));
        const ImageBuffer out = engine.render("n5000");
        EXPECT_FLOAT_EQ(out.pixel(39, 23)[1], 0.5f);
        // Checkpoints compute tiles earlier, never twice.
        EXPECT_EQ(engine.stats().nodes.at("n1").tiles, 6);
        EXPECT_EQ(engine.stats().nodes.at("n128").tiles, 6);
        EXPECT_EQ(engine.stats().nodes.at("n5000").tiles, 6);
    }
}

TEST(Engine, ImageSizeIsCheckedBeforeAllocating) {
    GraphBuilder g;
    g.add("huge", "Constant", {{"size", Value(Value::List{65536, 65536})}});
    Engine engine(g.build());
    try {
        engine.info("huge");
        FAIL();
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), ::testing::HasSubstr("node 'huge': the image would be 65536 x 65536 = 4294967296 "
                                                   "pixels, over the limit of 268435456 pixels per image"));
    }
    RenderOptions o;
    o.maxImagePixels = 100;
    GraphBuilder small;
    small.add("c", "Constant", {{"size", Value(Value::List{10, 11})}});
    EXPECT_THROW(Engine(small.build(), o).render("c"), Error);
}

TEST(Engine, StatsListEveryNode) {
    Scene s = sceneFromText(kTwoBranches);
    Engine engine(s.graph);
    engine.render("right");
    EXPECT_EQ(engine.stats().nodes.size(), 4u);
    for (const auto& [id, st] : engine.stats().nodes) EXPECT_LE(st.skippedTiles, st.tiles) << id;
}

}  // namespace

namespace {

// One input feeding two slots is one use per consuming tile: after the render nothing stays
// pinned, so the cache could free every tile as soon as its last consumer was done.
TEST(Engine, EveryDemandedUseIsReleased) {
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [200, 100], square: 10}
  - {id: self, type: Merge, in: src, b: src, operation: plus}
  - {id: film, type: ToFilmSpace, in: self}
  - {id: blur, type: Defocus, in: film, size: 9}
  - {id: back, type: FromFilmSpace, in: blur}
)");
    RenderOptions o;
    o.tileSize = 32;
    for (const char* id : {"self", "back"}) {
        Engine engine(s.graph, o);
        engine.render(id);
        EXPECT_EQ(engine.stats().unreleasedTileUses, 0) << id;
    }
}

// A forwarded tile shares its input's memory and is charged nothing; evicting it must not take
// its input's bytes off the account, or the cache would hold more than its budget.
TEST(Engine, CacheAccountsMatchWhatItHolds) {
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Constant, size: [256, 64], color: [0.1, 0.2, 0.3, 1]}
  - {id: same, type: ColorSpace, in: src, to: linear}
)");
    RenderOptions o;
    o.tileSize = 32;
    o.threads = 1;
    const size_t tileBytes = 32 * 32 * 4 * sizeof(float);
    o.cache = std::make_shared<Cache>(3 * tileBytes);
    Engine engine(s.graph, o);
    engine.render("same");
    EXPECT_EQ(engine.stats().nodes.at("same").skippedTiles, 16);
    const size_t held = engine.stats().cachedBytes;
    EXPECT_LE(held, o.cache->budgetBytes());
    // The source tiles still cached are those a second render does not compute again.
    engine.render("src");
    const long long kept = 16 - engine.stats().nodes.at("src").tiles;
    EXPECT_EQ(held, size_t(kept) * tileBytes);
}

// A tile's memory goes when its last consumer is done and the cache lets it go, not when the
// render ends: streamed to a file with no cache, a chain holds a few bands of tiles at a time,
// never its frames (each request's demand pins once kept every tile it computed to the end).
TEST(Engine, TilesGoWhenTheCacheLetsThemGoNotWhenTheRenderEnds) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || !defined(__GLIBC__)
    GTEST_SKIP() << "needs glibc's own allocator (mallinfo2); a sanitizer's keeps freed blocks in quarantine";
#else
    TempDir dir;
    const std::string out = dir.file("chain.exr");
    Scene s = sceneFromText(R"(filmcomp: 1
nodes:
  - {id: src, type: Checkerboard, size: [512, 8192], square: 16}
  - {id: a, type: Grade, in: src, gain: 2}
  - {id: b, type: Grade, in: a, offset: 0.1}
  - {id: out, type: Write, in: b, file: )" + out + R"(, bits: half, compression: none}
)");
    RenderOptions o;
    o.tileSize = 64;
    o.threads = 2;
    o.cache = std::make_shared<Cache>(0);
    const auto heapInUse = [] {
        const struct mallinfo2 m = mallinfo2();
        return m.uordblks + m.hblkhd;
    };
    const size_t before = heapInUse();
    std::atomic<size_t> peak{0};
    o.progress = [&](double) {
        const size_t now = heapInUse();
        size_t seen = peak.load();
        while (now > seen && !peak.compare_exchange_weak(seen, now)) {
        }
    };
    Engine(s.graph, o).renderOutputs();
    const size_t frame = size_t(512) * 8192 * 4 * sizeof(float);  // 64 MiB a node
    // Held to the end, the three nodes' tiles would be three frames.
    EXPECT_LT(peak.load() - std::min(before, peak.load()), frame / 2);
#endif
}

}  // namespace
