// Red team, scene text (issue 9): hostile YAML given to the real command line, in the scene file
// or in a --set value. Each case must end (no crash, no hang) with exit 0 or exit 1 and one
// clean line "filmcomp: error: ...", and leave the folder (the pre-existing out.exr, the scene
// file itself) exactly as it was unless the render was meant to succeed.
#include "tests/robustness/robustness_util.h"

#include <string>
#include <vector>

namespace {

using filmcomp::testing::CliResult;
using filmcomp::testing::readBytes;
using filmcomp::testing::shellQuote;
using namespace filmcomp::testing::robustness;

// Constant -> ToFilmSpace -> Defocus 'blur' -> FromFilmSpace -> Write: the scene the --set cases
// override.
std::string blurScene() {
    return sceneHeader() +
           "  - {id: c, type: Constant, size: [8, 8], color: [0.5, 0.25, 0.125, 1]}\n"
           "  - {id: film, type: ToFilmSpace, in: c}\n"
           "  - {id: blur, type: Defocus, in: film, size: 3}\n"
           "  - {id: back, type: FromFilmSpace, in: blur}\n"
           "  - {id: out, type: Write, in: back, file: out.exr}\n";
}

// A billion-laughs list: l0 holds 10 numbers, each further level 10 aliases of the one before,
// so l8 expands to 10^9 numbers from ~700 bytes of text. The whole list is one flow sequence.
std::string aliasBomb() {
    std::string s = "[&l0 [1,1,1,1,1,1,1,1,1,1]";
    for (int level = 1; level <= 8; ++level) {
        s += ", &l" + std::to_string(level) + " [";
        for (int i = 0; i < 10; ++i) s += (i ? ",*l" : "*l") + std::to_string(level - 1);
        s += "]";
    }
    return s + "]";
}

std::string nested(int depth, const std::string& open, const std::string& inner, const std::string& close) {
    std::string s;
    s.reserve(size_t(depth) * (open.size() + close.size()) + inner.size());
    for (int i = 0; i < depth; ++i) s += open;
    s += inner;
    for (int i = 0; i < depth; ++i) s += close;
    return s;
}

// --- Aliases ------------------------------------------------------------------------------

TEST(RobustSceneText, AliasBombAsParameterValue) {
    RobustFolder f;
    const std::string bomb = aliasBomb();
    ASSERT_LT(bomb.size(), 800u);
    f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: " + bomb + "}\n" +
            "  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, "expands to more than"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, AliasBombInSetValue) {
    RobustFolder f;
    f.scene(blurScene());
    const CliResult r = f.run("render scene.yaml --set " + shellQuote("blur.size=" + aliasBomb()), 30);
    EXPECT_TRUE(cleanFailure(r, "expands to more than"));
    EXPECT_TRUE(errorStartsWith(r, "--set blur.size"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, NodeThatIsAnAliasIsADuplicateAtTheAlias) {
    RobustFolder f;
    const std::string text = sceneHeader() +
                             "  - &n {id: a, type: Constant, size: [4, 4]}\n"
                             "  - *n\n"
                             "  - {id: out, type: Write, in: a, file: out.exr}\n";
    f.scene(text);
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "duplicate node id 'a'"));
    EXPECT_TRUE(errorAt(r, "scene.yaml", positionOf(text, "*n")));  // the second item, line 4
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, SelfReferencingAndUndefinedAliases) {
    // An anchor cannot be used inside itself (YAML has no cycles), and an alias with no anchor
    // is an error: neither may loop or crash.
    for (const char* value : {"&a [1, *a]", "*nope", "&a {x: *a}"}) {
        SCOPED_TRACE(value);
        RobustFolder f;
        f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: " + value + "}\n" +
                "  - {id: out, type: Write, in: c, file: out.exr}\n");
        const CliResult r = f.run("render scene.yaml", 20);
        EXPECT_TRUE(cleanFailure(r, "scene.yaml"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustSceneText, AnchorsOnScalarsAreAccepted) {
    RobustFolder f;
    f.scene(sceneHeader() +
            "  - {id: c, type: Constant, size: [&w 4, *w], color: [&h 0.5, *h, *h, 1]}\n"
            "  - {id: g, type: Grade, in: c, gain: &g 2}\n"
            "  - {id: g2, type: Grade, in: g, gain: *g}\n"
            "  - {id: out, type: Write, in: g2, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, MergeKeysGiveACleanOutcome) {
    // yaml-cpp does not implement `<<:`; whatever filmcomp makes of it, it is a clean outcome.
    RobustFolder f;
    f.scene(sceneHeader() +
            "  - &base {id: c, type: Constant, size: [4, 4]}\n"
            "  - {<<: *base, id: d}\n"
            "  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeededOrCleanFailure(r));
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

// --- Numbers ------------------------------------------------------------------------------

TEST(RobustSceneText, SubnormalLiteralIsAccepted) {
    RobustFolder f;
    const std::string text = sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: [0.5, 0.25, 0.125, 1]}\n"
                                             "  - {id: g, type: Grade, in: c, gain: 1e-310, offset: 4.9e-324}\n"
                                             "  - {id: out, type: Write, in: g, file: out.exr}\n";
    f.scene(text);
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, NumberBeyondDoubleRangeIsStillRejected) {
    // As tests/bad_scenes/032_number_out_of_double_range.yaml: an integer parameter, and a
    // number parameter.
    {
        RobustFolder f;
        const std::string text = sceneHeader() + "  - {id: a, type: Checkerboard, square: 1e400}\n";
        f.scene(text);
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "node 'a': 'square': expected a whole number, got '1e400'"));
        EXPECT_TRUE(errorAt(r, "scene.yaml", positionOf(text, "1e400")));
        EXPECT_TRUE(f.untouched());
    }
    {
        RobustFolder f;
        const std::string text = constantScene("  - {id: g, type: Grade, in: c, gain: 1e400}\n");
        f.scene(text);
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "1e400"));
        EXPECT_TRUE(errorAt(r, "scene.yaml", positionOf(text, "1e400")));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustSceneText, HugeIntegersInLevels) {
    // Beyond int64, beyond int32 (2^32 + 1 would wrap to 1), and negative beyond int32.
    for (const char* levels : {"99999999999999999999", "4294967297", "-2147483649", "1e18"}) {
        SCOPED_TRACE(levels);
        RobustFolder f;
        f.scene(blurScene().replace(blurScene().find("size: 3}"), 8, std::string("size: 3, levels: ") + levels + "}"));
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "levels"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustSceneText, CacheMegabytesBeyondAnySize) {
    RobustFolder f;
    f.scene("filmcomp: 1\nsettings: {cache_mb: 1e300}\nnodes:\n"
            "  - {id: c, type: Constant, size: [4, 4]}\n  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "cache_mb must be"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, ThreadsAndTileSizeBeyondAnySize) {
    for (const char* key : {"threads", "tile_size"}) {
        SCOPED_TRACE(key);
        RobustFolder f;
        const std::string text = std::string("filmcomp: 1\nsettings: {") + key + ": 1e300}\nnodes:\n"
                                 "  - {id: c, type: Constant, size: [4, 4]}\n"
                                 "  - {id: out, type: Write, in: c, file: out.exr}\n";
        f.scene(text);
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "scene.yaml"));
        EXPECT_TRUE(errorAt(r, "scene.yaml", positionOf(text, "1e300")));
        EXPECT_TRUE(f.untouched());
    }
}

// --- --set values -------------------------------------------------------------------------

TEST(RobustSceneText, SetMakingACycleNamesTheSet) {
    RobustFolder f;
    f.scene(sceneHeader() +
            "  - {id: c, type: Constant, size: [4, 4]}\n"
            "  - {id: g, type: Grade, in: c}\n"
            "  - {id: out, type: Write, in: g, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml --set g.in=g");
    EXPECT_TRUE(cleanFailure(r, "cycle"));
    EXPECT_TRUE(errorStartsWith(r, "--set g.in=g: "));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, SetWithABadValueNamesTheSet) {
    RobustFolder f;
    f.scene(blurScene());
    const CliResult r = f.run("render scene.yaml --set blur.size=-3");
    EXPECT_TRUE(cleanFailure(r, "--set blur.size=-3"));
    EXPECT_EQ(r.out.find("scene.yaml:"), std::string::npos) << "a --set error is not at a scene position: " << r.out;
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, SetNestedTooDeep) {
    RobustFolder f;
    f.scene(blurScene());
    const CliResult r = f.run("render scene.yaml --set " + shellQuote("blur.size=" + nested(10000, "[", "1", "]")), 30);
    EXPECT_TRUE(cleanFailure(r, "nested deeper than"));
    EXPECT_TRUE(errorStartsWith(r, "--set blur.size"));
    EXPECT_TRUE(f.untouched());
}

// --- Structure ----------------------------------------------------------------------------

TEST(RobustSceneText, IdWithADot) {
    // "v1.2" could never be addressed by --set v1.2.gain=...
    RobustFolder f;
    const std::string text = sceneHeader() +
                             "  - {id: v1.2, type: Constant, size: [4, 4]}\n"
                             "  - {id: out, type: Write, in: v1.2, file: out.exr}\n";
    f.scene(text);
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "must not contain '.'"));
    EXPECT_TRUE(errorAt(r, "scene.yaml", positionOf(text, "v1.2")));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, SecondYamlDocument) {
    RobustFolder f;
    f.scene(constantScene() + "---\n" + constantScene());
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "more than one YAML document"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, FlowSequencesNestedTooDeep) {
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: " + nested(10000, "[", "1", "]") +
            "}\n  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, "nested deeper than"));
    EXPECT_EQ(r.out.find("bad file"), std::string::npos) << r.out;
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, FlowMapsNestedTooDeep) {
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: " + nested(10000, "{a: ", "1", "}") +
            "}\n  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, "nested deeper than"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, UnclosedDeepNesting) {
    // 100000 '[' never closed: an error (syntax or depth), never a stack overflow.
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: c, type: Constant, color: " + std::string(100000, '[') + "\n");
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, "scene.yaml"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, KeysThatAreLists) {
    for (const char* node : {"{id: c, type: Constant, [4, 4]: size}", "{id: c, type: Constant, {a: 1}: size}",
                             "{[id]: c, type: Constant}"}) {
        SCOPED_TRACE(node);
        RobustFolder f;
        f.scene(sceneHeader() + "  - " + node + "\n  - {id: out, type: Write, in: c, file: out.exr}\n");
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "scene.yaml:"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustSceneText, TagsGiveACleanOutcome) {
    for (const char* node : {"{id: out, type: Write, in: c, file: !!binary b3V0LmV4cg==}",
                             "{id: out, type: Write, in: c, file: !custom out.exr}",
                             "{id: out, type: Write, in: !!int c, file: out.exr}",
                             "{id: out, type: Write, in: c, file: !<tag:yaml.org,2002:str> out.exr}"}) {
        SCOPED_TRACE(node);
        RobustFolder f;
        f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [!!int 4, !!float 4]}\n  - " + node + "\n");
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(succeededOrCleanFailure(r));
        EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
    }
}

TEST(RobustSceneText, EmptyNodeList) {
    RobustFolder f;
    f.scene("filmcomp: 1\nnodes: []\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "no output"));
    EXPECT_TRUE(f.untouched());
}

// --- Bytes --------------------------------------------------------------------------------

TEST(RobustSceneText, ByteOrderMarkIsAccepted) {
    RobustFolder f;
    f.scene("\xEF\xBB\xBF" + constantScene());
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, CrlfLineEndingsWork) {
    RobustFolder f;
    std::string text = constantScene("  - {id: g, type: Grade, in: c, gain: 2}\n");
    std::string crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    f.scene(crlf);
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, CrlfErrorsStillOneLine) {
    // The CR of a CRLF scene must not leak into the error line.
    RobustFolder f;
    std::string text = sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], nonsense: 1}\n"
                                       "  - {id: out, type: Write, in: c, file: out.exr}\n";
    std::string crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    f.scene(crlf);
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, {"nonsense", "scene.yaml:3:"}));  // a CRLF is one line break
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, NulByteInAnId) {
    // YAML streams cannot hold NUL (it is not a printable character).
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: c" + std::string(1, '\0') + "x, type: Constant, size: [4, 4]}\n" +
            "  - {id: out, type: Write, in: c, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "scene.yaml"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, NulByteInACommentHidesNothing) {
    // Refused, or accepted as a comment: but a reader stopping at the NUL would silently drop
    // the Write below it, so on success out.exr must have been rewritten.
    RobustFolder f;
    f.scene(constantScene().insert(constantScene().find("  - {id: out"), std::string("# a\0b\n", 6)));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeededOrCleanFailure(r, {"scene.yaml"}));
    if (r.status == 0) {
        EXPECT_NE(readBytes(f.path("out.exr")), plateExrBytes()) << "the Write after the NUL did not run";
    }
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

TEST(RobustSceneText, InvalidUtf8InIdsAndPaths) {
    // Bytes that are not UTF-8 (a lone continuation byte, an overlong '/', 0xFF): accepted as
    // they are or refused, but the error line stays one line of text.
    for (const std::string& bad : {std::string("\x80"), std::string("\xC0\xAF"), std::string("\xFF\xFE")}) {
        RobustFolder f;
        f.scene(sceneHeader() + "  - {id: c" + bad + ", type: Constant, size: [4, 4]}\n" +
                "  - {id: out, type: Write, in: c" + bad + ", file: out" + bad + ".exr}\n");
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(succeededOrCleanFailure(r));
        if (r.status != 0) {
            EXPECT_TRUE(f.untouched());
        } else {
            for (const std::string& d : f.damage())  // a new file beside out.exr, nothing else
                EXPECT_TRUE(d.rfind("work/out", 0) == 0 && d.rfind("work/out.exr was", 0) != 0) << d;
        }
    }
}

TEST(RobustSceneText, OneMegabyteSingleLineScene) {
    // The whole scene as one flow map on one line: a Write and ~20000 unused Constants.
    std::string text = "{filmcomp: 1, nodes: [{id: c, type: Constant, size: [4, 4]}, "
                       "{id: out, type: Write, in: c, file: out.exr}";
    for (int i = 0; text.size() < (1u << 20); ++i)
        text += ", {id: n" + std::to_string(i) + ", type: Constant, size: [1, 1]}";
    text += "]}\n";
    RobustFolder f;
    f.scene(text);
    const CliResult r = f.run("render scene.yaml --quiet", 60);
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, HundredThousandConstantsWithoutOutput) {
    static const std::string text = [] {
        std::string t = sceneHeader();
        t.reserve(100000 * 48);
        for (int i = 0; i < 100000; ++i) t += "  - {id: n" + std::to_string(i) + ", type: Constant, size: [1, 1]}\n";
        return t;
    }();
    RobustFolder f;
    f.scene(text);
    const CliResult r = f.run("render scene.yaml", 60);
    EXPECT_TRUE(cleanFailure(r, "no output"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustSceneText, VeryLongIdIsAccepted) {
    RobustFolder f;
    const std::string id(10000, 'x');
    f.scene(sceneHeader() + "  - {id: " + id + ", type: Constant, size: [4, 4]}\n" +
            "  - {id: out, type: Write, in: " + id + ", file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustSceneText, IdsWithSpacesAndUnicodeAreAccepted) {
    RobustFolder f;
    f.scene(sceneHeader() +
            "  - {id: \"my plate\", type: Constant, size: [4, 4]}\n"
            "  - {id: \xC3\xA9\x63ran_\xE6\x97\xA5\xE6\x9C\xAC, type: Grade, in: \"my plate\", gain: 2}\n"
            "  - {id: \"sortie \xF0\x9F\x8E\xAC\", type: Write, in: \xC3\xA9\x63ran_\xE6\x97\xA5\xE6\x9C\xAC, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

}  // namespace
