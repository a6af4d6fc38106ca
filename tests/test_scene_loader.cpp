// Every scene-file mistake is an Error naming file, line and column.
#include "tests/test_util.h"

using filmcomp::testing::loadError;
using ::testing::HasSubstr;

namespace {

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
                                             {filmcomp::parseOverride("a.square=7")});
    const filmcomp::Value* v = filmcomp::NodeParams(s.graph->entry(0).decl).find("square");
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->asInt(), 7);
}

TEST(SceneLoader, OverrideReachesIntoMaps) {
    filmcomp::Scene s = filmcomp::parseScene(
        scene("  - {id: c, type: Checkerboard}\n  - {id: f, type: ToFilmSpace, in: c, curve: {gamma: 2.2}}\n"), "test.yaml",
        "", {filmcomp::parseOverride("f.curve.gamma=1.5")});
    const filmcomp::Value* curve = filmcomp::NodeParams(s.graph->entry(1).decl).find("curve");
    ASSERT_NE(curve, nullptr);
    EXPECT_EQ(curve->find("gamma")->asNumber(), 1.5);
    EXPECT_EQ(curve->asMap().size(), 1u);
}

TEST(SceneLoader, OverrideErrors) {
    EXPECT_THROW(filmcomp::parseOverride("nodot=3"), filmcomp::Error);
    try {
        filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                             {filmcomp::parseOverride("b.square=7")});
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no node 'b'"));
    }
    try {
        filmcomp::parseScene(scene("  - {id: a, type: Checkerboard}\n"), "test.yaml", "",
                             {filmcomp::parseOverride("a.square=huge")});
        FAIL();
    } catch (const filmcomp::Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("--set a.square: node 'a': 'square': expected a whole number"));
    }
}

TEST(SceneLoader, MissingSceneFile) {
    EXPECT_THROW(filmcomp::loadScene("/nonexistent/scene.yaml"), filmcomp::Error);
    EXPECT_THROW(filmcomp::loadScene("/tmp"), filmcomp::Error);
}

}  // namespace
