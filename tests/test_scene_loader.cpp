// Every scene-file mistake is an Error naming file, line and column.
#include "tests/test_util.h"

using filmcomp::testing::loadError;
using ::testing::HasSubstr;

namespace {

// LoadOptions with one --set.
filmcomp::LoadOptions overriding(const std::string& text) {
    filmcomp::LoadOptions options;
    options.overrides = {filmcomp::parseOverride(text)};
    return options;
}

const char* kHeader = "filmcomp: 1\nnodes:\n";

std::string scene(const std::string& nodes) { return std::string(kHeader) + nodes; }

TEST(SceneLoader, ValidSceneLoads) {
    EXPECT_EQ(loadError(scene("  - {id: a, type: Checkerboard, size: [64, 32]}\n"
                              "  - {id: b, type: Grade, in: a, gain: [1.2, 1.0, 0.9]}\n")),
              "");
}

TEST(SceneLoader, MissingVersionKey) {
    EXPECT_THAT(loadError("nodes:\n  - {id: a, type: Checkerboard}\n"),
                HasSubstr("test.yaml:1:1: missing 'filmcomp'"));
}

TEST(SceneLoader, UnsupportedVersion) {
    EXPECT_THAT(loadError("filmcomp: 2\nnodes: []\n"), HasSubstr("test.yaml:1:11: unsupported scene format version 2"));
}

TEST(SceneLoader, SyntaxErrorHasLine) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard\n  - {id: b}\n")), HasSubstr("test.yaml:4:"));
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard\n  - {id: b}\n")), HasSubstr("YAML syntax error"));
}

TEST(SceneLoader, UnknownTopLevelKey) {
    EXPECT_THAT(loadError("filmcomp: 1\nnodez: []\n"), HasSubstr("test.yaml:2:8: unknown key 'nodez' in the scene"));
}

TEST(SceneLoader, UnknownNodeType) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Blurr}\n")),
                HasSubstr("test.yaml:3:5: node 'a': unknown node type 'Blurr'"));
}

TEST(SceneLoader, UnknownNodeKey) {
    EXPECT_THAT(loadError(scene("  - id: a\n    type: Checkerboard\n    squares: 4\n")),
                HasSubstr("test.yaml:5:14: node 'a': unknown key 'squares' for Checkerboard"));
}

TEST(SceneLoader, WrongValueType) {
    EXPECT_THAT(loadError(scene("  - id: a\n    type: Checkerboard\n    square: big\n")),
                HasSubstr("test.yaml:5:13: node 'a': 'square': expected a whole number, got 'big'"));
    EXPECT_THAT(loadError(scene("  - id: a\n    type: Checkerboard\n    size: 12\n")),
                HasSubstr("test.yaml:5:11: node 'a': 'size': expected a list"));
}

TEST(SceneLoader, BadValueRange) {
    EXPECT_THAT(loadError(scene("  - id: a\n    type: Checkerboard\n    size: [0, 10]\n")),
                HasSubstr("test.yaml:5:11: node 'a': 'size': width and height must be whole numbers"));
}

TEST(SceneLoader, DuplicateIds) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard}\n  - {id: a, type: Checkerboard}\n")),
                HasSubstr("test.yaml:4:5: duplicate node id 'a' (first declared at test.yaml:3:5)"));
}

TEST(SceneLoader, DuplicateKeys) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard, square: 2, square: 3}\n")),
                HasSubstr("test.yaml:3:44: duplicate key 'square'"));
}

TEST(SceneLoader, UnknownInputId) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Grade, in: nowhere}\n")),
                HasSubstr("test.yaml:3:30: node 'a': input 'in' names unknown node 'nowhere'"));
}

TEST(SceneLoader, MissingRequiredInput) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Grade, gain: 2}\n")),
                HasSubstr("test.yaml:3:5: node 'a': missing required key 'in' for Grade"));
}

TEST(SceneLoader, Cycle) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Grade, in: b}\n  - {id: b, type: Grade, in: a}\n")),
                HasSubstr("cycle in the graph: "));
    EXPECT_THAT(loadError(scene("  - {id: a, type: Grade, in: b}\n  - {id: b, type: Grade, in: a}\n")),
                HasSubstr("test.yaml:3:5"));
}

TEST(SceneLoader, SelfLoop) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Grade, in: a}\n")),
                HasSubstr("test.yaml:3:5: node 'a': cycle in the graph: a -> a"));
}

TEST(SceneLoader, NodeIsNotAMap) {
    EXPECT_THAT(loadError(scene("  - just a string\n")), HasSubstr("test.yaml:3:5: each node is a map"));
}

TEST(SceneLoader, MissingType) {
    EXPECT_THAT(loadError(scene("  - {id: a}\n")), HasSubstr("test.yaml:3:5: missing 'type' for this node"));
}

TEST(SceneLoader, BadSettings) {
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {tile_size: 3}\nnodes: []\n"),
                HasSubstr("test.yaml:2:23: tile_size must be between 8 and 4096"));
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {tiles: 3}\nnodes: []\n"),
                HasSubstr("test.yaml:2:19: unknown key 'tiles' in settings"));
}

TEST(SceneLoader, OverrideReplacesParameter) {
    filmcomp::Scene s = filmcomp::parseScene(scene("  - {id: a, type: Checkerboard, square: 2}\n"), "test.yaml", "",
                                             overriding("a.square=7"));
    const filmcomp::Value* v = filmcomp::NodeParams(s.graph->entry(0).decl).find("square");
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->asInt(), 7);
}

TEST(SceneLoader, OverrideReachesIntoMaps) {
    filmcomp::Scene s = filmcomp::parseScene(
        scene("  - {id: c, type: Checkerboard}\n  - {id: f, type: ToFilmSpace, in: c, curve: {gamma: 2.2}}\n"), "test.yaml",
        "", overriding("f.curve.gamma=1.5"));
    const filmcomp::Value* curve = filmcomp::NodeParams(s.graph->entry(1).decl).find("curve");
    ASSERT_NE(curve, nullptr);
    EXPECT_EQ(curve->find("gamma")->asNumber(), 1.5);
    EXPECT_EQ(curve->asMap().size(), 1u);
}

TEST(SceneLoader, OverrideErrors) {
    EXPECT_THROW(filmcomp::parseOverride("nodot=3"), filmcomp::Error);
    try {
        filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                             overriding("b.square=7"));
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no node 'b'"));
    }
    try {
        filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                             overriding("a.square=huge"));
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("--set a.square=huge: node 'a': 'square': expected a whole number"));
    }
}

TEST(SceneLoader, OverrideSetsSettings) {
    const std::string text = "filmcomp: 1\nsettings:\n  threads: 4\n  camera: {focal_length_mm: 50, fstop: 2.8}\n"
                             "nodes:\n  - {id: a, type: Checkerboard}\n";
    filmcomp::LoadOptions options;
    for (const char* set : {"settings.threads=1", "settings.tile_size=64", "settings.camera.focus_distance=2"})
        options.overrides.push_back(filmcomp::parseOverride(set));
    const filmcomp::Scene s = filmcomp::parseScene(text, "test.yaml", "", options);
    EXPECT_EQ(s.settings.threads, 1);
    EXPECT_EQ(s.settings.tileSize, 64);
    // A key of the camera is set; the file's others stay.
    ASSERT_NE(s.settings.camera.find("focus_distance"), nullptr);
    EXPECT_EQ(s.settings.camera.find("focus_distance")->asNumber(), 2);
    EXPECT_EQ(s.settings.camera.find("fstop")->asNumber(), 2.8);
    // Settings the file does not have at all.
    const filmcomp::Scene bare = filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                                                      overriding("settings.cache_mb=16"));
    EXPECT_EQ(bare.settings.cacheMegabytes, 16);
}

TEST(SceneLoader, OverriddenSettingsAreCheckedAsTheFileIs) {
    const std::string text = scene("  - {id: a, type: Checkerboard}\n");
    EXPECT_EQ(loadError(text, overriding("settings.threads=-1")),
              "--set settings.threads=-1: threads must be 0 (all cores) to 1024, got -1");
    EXPECT_THAT(loadError(text, overriding("settings.thread=1")),
                ::testing::StartsWith("--set settings.thread=1: unknown key 'thread' in settings (accepted: "));
    EXPECT_THAT(loadError(text, overriding("settings.camera=3")),
                ::testing::StartsWith("--set settings.camera=3: 'camera': expected a map"));
    // Settings that are no map are the file's mistake, wherever --set puts a key.
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: 3\nnodes: []\n", overriding("settings.threads=1")),
                ::testing::StartsWith("test.yaml:2:11: "));
    // A node called settings cannot be told from them.
    EXPECT_THAT(loadError(scene("  - {id: settings, type: Checkerboard}\n"), overriding("settings.threads=1")),
                HasSubstr("'settings' names the scene's settings, and also a node"));
}

// "Billion laughs": ten lists of ten aliases of the previous one, 10^9 values from 700 bytes.
std::string aliasBomb() {
    std::string text = "[&l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]";
    for (int level = 1; level <= 8; ++level) {
        text += ", &l" + std::to_string(level) + " [";
        for (int i = 0; i < 10; ++i) text += (i ? ", *l" : "*l") + std::to_string(level - 1);
        text += "]";
    }
    return text + "]";
}

TEST(SceneLoader, AliasBombIsRefusedBeforeItExpands) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard, size: " + aliasBomb() + "}\n")),
                HasSubstr("expands to more than 1000000 values"));
    try {
        filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                             overriding("a.size=" + aliasBomb()));
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), ::testing::StartsWith("--set a.size:1:"));
        EXPECT_THAT(e.what(), HasSubstr("expands to more than"));
    }
}

TEST(SceneLoader, AliasesAreAllowedAndKeepTheirOwnPosition) {
    // A modest alias is fine; an alias that repeats a node is reported where the alias stands.
    EXPECT_EQ(loadError(scene("  - {id: a, type: Checkerboard, size: &s [64, 32]}\n"
                              "  - {id: b, type: Checkerboard, size: *s}\n")),
              "");
    EXPECT_THAT(loadError(scene("  - &n {id: a, type: Checkerboard}\n  - *n\n")),
                HasSubstr("test.yaml:4:5: duplicate node id 'a'"));
}

TEST(SceneLoader, OneDocumentPerSceneFile) {
    EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard}\n---\nfilmcomp: 1\n")),
                HasSubstr("more than one YAML document"));
    EXPECT_EQ(loadError(scene("  - {id: a, type: Checkerboard}\n...\n")), "");
}

TEST(SceneLoader, DeepNestingIsAClearError) {
    for (int depth : {150, 5000, 100000}) {
        const std::string deep = std::string(size_t(depth), '[') + std::string(size_t(depth), ']');
        EXPECT_THAT(loadError(scene("  - {id: a, type: Checkerboard, size: " + deep + "}\n")),
                    HasSubstr("nested deeper than 100 levels"))
            << depth;
    }
}

TEST(SceneLoader, SubnormalAndUnderflowingNumbersAreNumbers) {
    EXPECT_EQ(loadError(scene("  - {id: a, type: Checkerboard}\n  - {id: g, type: Grade, in: a, gain: 1e-310}\n")),
              "");
    EXPECT_EQ(filmcomp::Value::scalar("1e-310").asNumber(), 1e-310);
    EXPECT_EQ(filmcomp::Value::scalar("1e-400").asNumber(), 0.0);
    EXPECT_FALSE(filmcomp::Value::scalar("1e400").isNumber());
}

TEST(SceneLoader, IdsHaveNoDots) {
    EXPECT_THAT(loadError(scene("  - {id: v1.2, type: Checkerboard}\n")),
                HasSubstr("test.yaml:3:10: node id 'v1.2' must not contain '.'"));
}

TEST(SceneLoader, SettingsStayInRange) {
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {cache_mb: 1e300}\nnodes: []\n"),
                HasSubstr("test.yaml:2:22: cache_mb must be between 0 and"));
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {threads: 1e300}\nnodes: []\n"), HasSubstr("whole number"));
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {max_image_pixels: 0}\nnodes: []\n"),
                HasSubstr("max_image_pixels must be"));
}

TEST(SceneLoader, ErrorsFromSetNameTheArgument) {
    const std::string text = scene("  - {id: a, type: Checkerboard}\n  - {id: g, type: Grade, in: a}\n");
    try {
        filmcomp::parseScene(text, "test.yaml", "", overriding("g.in=g"));
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), ::testing::StartsWith("--set g.in=g: node 'g': cycle"));
    }
}

TEST(SceneLoader, PathsWithNulBytesAreRefused) {
    EXPECT_THAT(loadError(scene("  - {id: r, type: Read, file: \"sub/safe.exr\\0/../../escaped.exr\"}\n")),
                HasSubstr("the path contains a NUL byte"));
}

TEST(SceneLoader, MissingSceneFile) {
    EXPECT_THROW(filmcomp::loadScene("/nonexistent/scene.yaml"), filmcomp::Error);
    EXPECT_THROW(filmcomp::loadScene("/tmp"), filmcomp::Error);
}

}  // namespace
