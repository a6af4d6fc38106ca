// Sources handed in by an embedding program (InMemory nodes), and graphs changed in code.
#include "tests/test_util.h"

#include <cmath>
#include <limits>

namespace filmcomp::testing {
namespace {

using ::testing::HasSubstr;

// Pixels whose every value differs, NaN and Inf included: they must come back as they went in.
MemoryImage ramp(int width, int height, std::vector<std::string> channels = {"R", "G", "B", "Z"}) {
    MemoryImage image;
    image.pixels = ImageBuffer({0, 0, width, height}, int(channels.size()));
    image.channels = std::move(channels);
    float* px = image.pixels.data();
    for (size_t i = 0; i < image.pixels.pixelCount() * size_t(image.pixels.channels()); ++i) px[i] = float(i) * 0.25f;
    px[1] = std::numeric_limits<float>::quiet_NaN();
    px[2] = std::numeric_limits<float>::infinity();
    return image;
}

TEST(InMemory, GivesBackThePixelsItHolds) {
    const MemoryImage image = ramp(300, 200);
    GraphBuilder g;
    g.addImage("plate", image);
    Engine engine(g.build(), isolatedOptions(2, 64));
    const ImageInfo info = engine.info("plate");
    EXPECT_EQ(info.channels, image.channels);
    EXPECT_EQ(info.dataWindow, image.pixels.box());
    EXPECT_EQ(info.format, image.pixels.box()) << "the display window defaults to the data window";
    EXPECT_TRUE(sameBits(engine.render("plate"), image.pixels)) << "NaN, Inf and every other value as handed in";
    const Box2i region{70, 30, 250, 190};
    const ImageBuffer part = engine.render("plate", region);
    ImageBuffer expected(region, 4);
    expected.copyFrom(image.pixels);
    EXPECT_TRUE(sameBits(part, expected));
}

TEST(InMemory, KeepsFormatAndMetadata) {
    MemoryImage image = ramp(64, 32, {"Y"});
    image.pixels = ImageBuffer({10, 5, 74, 37}, 1);
    image.format = {0, 0, 100, 50};
    image.metadata["oiio:ColorSpace"] = "ACEScg";
    GraphBuilder g;
    g.addImage("plate", image);
    Engine engine(g.build(), isolatedOptions());
    const ImageInfo info = engine.info("plate");
    EXPECT_EQ(info.format, (Box2i{0, 0, 100, 50}));
    EXPECT_EQ(info.dataWindow, (Box2i{10, 5, 74, 37}));
    EXPECT_EQ(info.metadata.at("oiio:ColorSpace"), "ACEScg");
}

// The cache knows pixels by their contents: the same pixels in a new graph are not computed
// again, changed pixels are.
TEST(InMemory, TilesAreKeyedByThePixels) {
    auto options = isolatedOptions(2, 64);
    const MemoryImage image = ramp(128, 128);
    GraphBuilder g;
    g.addImage("plate", image).add("grade", "Grade", {{"in", Value("plate")}, {"gain", Value(2.0)}});
    {
        Engine engine(g.build(), options);
        engine.render("grade");
        EXPECT_EQ(engine.stats().nodes.at("grade").tiles, 4);
    }
    auto graph = g.build()->withImage("plate", image);
    {
        Engine engine(graph, options);
        engine.render("grade");
        EXPECT_EQ(engine.stats().nodes.at("grade").tiles, 0) << "same pixels: served from the cache";
    }
    MemoryImage changed = image;
    changed.pixels.pixel(100, 100)[0] += 1;
    Engine engine(graph->withImage("plate", changed), options);
    const ImageBuffer out = engine.render("grade");
    EXPECT_EQ(engine.stats().nodes.at("grade").tiles, 4) << "changed pixels: computed again";
    EXPECT_EQ(out.pixel(100, 100)[0], 2 * changed.pixels.pixel(100, 100)[0]);
}

TEST(InMemory, ReplacesANodeOfALoadedScene) {
    const Scene scene = sceneFromText("filmcomp: 1\nnodes:\n"
                                      "  - {id: plate, type: Constant, size: [64, 64], color: 0.5}\n"
                                      "  - {id: grade, type: Grade, in: plate, gain: 3}\n");
    const MemoryImage image = ramp(40, 20, {"R", "G", "B"});
    Engine engine(scene.graph->withImage("plate", image), isolatedOptions());
    const ImageBuffer out = engine.render("grade");
    EXPECT_EQ(out.box(), image.pixels.box());
    EXPECT_EQ(out.pixel(39, 19)[2], 3 * image.pixels.pixel(39, 19)[2]);
}

TEST(InMemory, RefusesWhatIsNotAnImage) {
    auto error = [](MemoryImage image) {
        try {
            GraphBuilder().addImage("plate", std::move(image)).build();
        } catch (const Error& e) {
            EXPECT_EQ(e.nodeId(), "plate");
            return e.message();
        }
        return std::string();
    };
    MemoryImage names = ramp(4, 4);
    names.channels = {"R", "G", "B"};
    EXPECT_THAT(error(names), HasSubstr("has 4 channels but 3 channel names"));
    names.channels = {"R", "G", "R", "Z"};
    EXPECT_THAT(error(names), HasSubstr("names channel 'R' twice"));
    names.channels = {"R", "", "B", "Z"};
    EXPECT_THAT(error(names), HasSubstr("a channel without a name"));
    EXPECT_THAT(error(MemoryImage{}), HasSubstr("has no pixels"));
}

// A scene may declare where the program's pixels go, but cannot give them.
TEST(InMemory, InASceneFileItNamesWhereThePixelsComeFrom) {
    EXPECT_THAT(loadError("filmcomp: 1\nnodes:\n  - {id: plate, type: InMemory}\n"),
                HasSubstr("test.yaml:3:5: node 'plate': no image was handed in"));
}

TEST(GraphInCode, WithParamsChangesOneNodeAndKeepsTheRest) {
    const Scene scene = sceneFromText("filmcomp: 1\nnodes:\n"
                                      "  - {id: plate, type: Constant, size: [32, 32], color: 0.5}\n"
                                      "  - {id: grade, type: Grade, in: plate, gain: 3}\n");
    auto options = isolatedOptions();
    Engine(scene.graph, options).render("grade");
    auto changed = scene.graph->withParams("grade", {{"gain", Value(4.0)}, {"offset", Value(0.25)}});
    Engine engine(changed, options);
    EXPECT_FLOAT_EQ(engine.render("grade").pixel(0, 0)[0], 0.5f * 4 + 0.25f);
    EXPECT_EQ(engine.stats().nodes.at("plate").tiles, 0) << "the unchanged source keeps its cached tiles";
    EXPECT_EQ(scene.graph->declarations().size(), 2u);

    try {
        scene.graph->withParams("nosuch", {{"gain", Value(1.0)}});
        ADD_FAILURE() << "no error for an unknown node";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no node 'nosuch'"));
    }
    try {
        scene.graph->withParams("grade", {{"gian", Value(1.0)}});
        ADD_FAILURE() << "no error for an unknown parameter";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "grade");
        EXPECT_THAT(e.what(), HasSubstr("unknown key 'gian'"));
    }
}

TEST(GraphInCode, ChangesKeepTheFrameOfAShot) {
    const Scene scene = sceneFromText("filmcomp: 1\nsettings: {frames: 1-10}\nnodes:\n"
                                      "  - {id: plate, type: Constant, size: [8, 8], color: {keys: [[1, 0], [10, 9]]}}\n"
                                      "  - {id: grade, type: Grade, in: plate}\n");
    auto atFive = scene.graph->atFrame(5)->withParams("grade", {{"gain", Value(2.0)}});
    ASSERT_TRUE(atFive->frame());
    EXPECT_EQ(*atFive->frame(), 5);
    EXPECT_FLOAT_EQ(Engine(atFive, isolatedOptions()).render("grade").pixel(0, 0)[0], 8.0f);
}

}  // namespace
}  // namespace filmcomp::testing
