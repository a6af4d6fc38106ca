// Progress: the engine's fraction covers every tile a render computes and the writing of its
// files, only rises and ends at 1; the CLI's display turns it into a bar, farm log lines or
// nothing.
#include "engine/cli/progress_display.h"
#include "tests/test_util.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

using namespace filmcomp;
using namespace filmcomp::cli;
using filmcomp::testing::isolatedOptions;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;

namespace fs = std::filesystem;

namespace {

// Checkerboard -> film space -> Defocus -> back, and a Write of it when `out` is given.
std::string chainScene(const std::string& out = "") {
    std::string yaml = "filmcomp: 1\nnodes:\n"
                       "  - {id: src, type: Checkerboard, size: [160, 96], square: 7}\n"
                       "  - {id: film, type: ToFilmSpace, in: src}\n"
                       "  - {id: blur, type: Defocus, in: film, size: 9}\n"
                       "  - {id: back, type: FromFilmSpace, in: blur}\n";
    if (!out.empty()) yaml += "  - {id: out, type: Write, in: back, file: '" + out + "'}\n";
    return yaml;
}

long long tilesComputed(const Engine& engine) {
    long long tiles = 0;
    for (const auto& [id, s] : engine.stats().nodes) tiles += s.tiles;
    return tiles;
}

void expectRisingToOne(const std::vector<double>& values) {
    ASSERT_FALSE(values.empty());
    EXPECT_TRUE(std::is_sorted(values.begin(), values.end()));
    EXPECT_EQ(values.back(), 1.0);
    EXPECT_GT(values.front(), 0.0);
}

struct Layout {
    int threads, tileSize;
};
const Layout kLayouts[] = {{1, 16}, {1, 64}, {2, 16}, {2, 64}};

}  // namespace

TEST(Progress, RenderReportsRisingFractionsEndingAtOne) {
    for (const Layout& layout : kLayouts) {
        SCOPED_TRACE(std::to_string(layout.threads) + " threads, tiles of " + std::to_string(layout.tileSize));
        std::vector<double> values;
        RenderOptions o = isolatedOptions(layout.threads, layout.tileSize);
        o.progress = [&](double f) { values.push_back(f); };
        Engine engine(sceneFromText(chainScene()).graph, o);
        engine.render("back");
        expectRisingToOne(values);
        // One report per tile of any node: the first is an upstream tile's, since no tile of
        // `back` is done before the tiles it reads.
        EXPECT_EQ(values.size(), size_t(tilesComputed(engine)));
        EXPECT_DOUBLE_EQ(values.front(), 1.0 / double(tilesComputed(engine)));
    }
}

TEST(Progress, RenderOutputsReportsRisingFractionsEndingAtOne) {
    for (const Layout& layout : kLayouts) {
        SCOPED_TRACE(std::to_string(layout.threads) + " threads, tiles of " + std::to_string(layout.tileSize));
        TempDir dir;
        std::vector<double> values;
        RenderOptions o = isolatedOptions(layout.threads, layout.tileSize);
        o.progress = [&](double f) { values.push_back(f); };
        Engine engine(sceneFromText(chainScene(dir.file("out.exr"))).graph, o);
        engine.renderOutputs();
        expectRisingToOne(values);
        const long long sinkTiles = engine.stats().nodes.at("out").tiles;
        EXPECT_LT(values.front(), 1.0 / double(sinkTiles));  // upstream tiles count
    }
}

TEST(Progress, ARenderOfCachedTilesStillEndsAtOne) {
    RenderOptions o = isolatedOptions(2, 32);
    std::vector<double> values;
    o.progress = [&](double f) { values.push_back(f); };
    Engine engine(sceneFromText(chainScene()).graph, o);
    engine.render("back");
    values.clear();
    engine.render("back");  // every tile from the cache: nothing to count but the end
    EXPECT_EQ(values, std::vector<double>{1.0});
}

// Values arrive while the file is written: after every tile is done (the temporary the file is
// written into exists only during writeOutput) and before the end.
TEST(Progress, CountsTheWritingOfTheFile) {
    TempDir dir;
    const std::string yaml = "filmcomp: 1\nnodes:\n"
                             "  - {id: src, type: Checkerboard, size: [640, 1200], square: 7}\n"
                             "  - {id: out, type: Write, in: src, file: '" + dir.file("out.exr") + "'}\n";
    std::vector<double> values, whileWriting;
    RenderOptions o = isolatedOptions(2, 64);
    o.progress = [&](double f) {
        values.push_back(f);
        const bool writing = fs::directory_iterator(dir.path()) != fs::directory_iterator();
        if (writing && f < 1.0) whileWriting.push_back(f);
    };
    Engine(sceneFromText(yaml).graph, o).renderOutputs();
    expectRisingToOne(values);
    EXPECT_FALSE(whileWriting.empty());
    EXPECT_TRUE(fs::exists(dir.file("out.exr")));
}

TEST(Progress, ParsesModesAndChoosesOneByTheTerminal) {
    EXPECT_EQ(parseProgressMode("bar"), ProgressMode::Bar);
    EXPECT_EQ(parseProgressMode("lines"), ProgressMode::Lines);
    EXPECT_EQ(parseProgressMode("none"), ProgressMode::None);
    EXPECT_THROW(parseProgressMode("fancy"), Error);
    EXPECT_EQ(defaultProgressMode(true, true), ProgressMode::None);
    EXPECT_EQ(defaultProgressMode(false, true), ProgressMode::Bar);
    EXPECT_EQ(defaultProgressMode(false, false), ProgressMode::Lines);
}

TEST(Progress, FormatsDurationsAndEstimates) {
    EXPECT_EQ(durationText(1.83), "1.8 s");
    EXPECT_EQ(durationText(59.97), "1 min 0 s");
    EXPECT_EQ(durationText(75), "1 min 15 s");
    EXPECT_EQ(durationText(3725), "1 h 2 min");

    EXPECT_FALSE(secondsLeft(0.01, 10));  // too little done
    EXPECT_FALSE(secondsLeft(0.5, 0.5));  // too early
    EXPECT_DOUBLE_EQ(secondsLeft(0.25, 4).value(), 12.0);
    EXPECT_DOUBLE_EQ(secondsLeft(1.0, 4).value(), 0.0);

    EXPECT_EQ(timeLeftText(0.2), "about 1 s left");
    EXPECT_EQ(timeLeftText(12.4), "about 12 s left");
    EXPECT_EQ(timeLeftText(180), "about 3 min left");
    EXPECT_EQ(timeLeftText(5400), "about 1.5 h left");
}

TEST(Progress, BarLineShowsFractionTimesAndFrame) {
    EXPECT_EQ(barLine(0.5, 4, secondsLeft(0.5, 4), ""), "[##########          ]  50%  4.0 s, about 4 s left");
    EXPECT_EQ(barLine(0.29, 0.3, secondsLeft(0.29, 0.3), "frame 1004 (12/100)"),
              "[#####               ]  29%  0.3 s, estimating  frame 1004 (12/100)");
    EXPECT_EQ(barLine(1.0, 75, secondsLeft(1.0, 75), ""), "[####################] 100%  1 min 15 s, about 1 s left");
}

namespace {

// What a ShotProgress wrote, once it is gone.
class Captured {
public:
    Captured() : file_(std::tmpfile()) {}
    ~Captured() { std::fclose(file_); }
    std::FILE* file() const { return file_; }
    std::string text() const {
        std::fflush(file_);
        std::rewind(file_);
        std::string all;
        char chunk[4096];
        for (size_t n; (n = std::fread(chunk, 1, sizeof chunk, file_)) > 0;) all.append(chunk, n);
        return all;
    }

private:
    std::FILE* file_;
};

}  // namespace

TEST(Progress, LinesModeWritesOneLinePerFrame) {
    Captured out;
    {
        ShotProgress shot(ProgressMode::Lines, 3, out.file());
        shot.startFrame(1004);
        shot.update(0.5);
        shot.finishFrame(1004);
        shot.skipFrame(1005, "output exists");
        shot.message("filmcomp: warning: something");
        shot.startFrame(1006);
        shot.finishFrame(1006);
    }
    EXPECT_EQ(out.text(),
              "frame 1004 done in 0.0 s (1/3)\n"
              "frame 1005 skipped: output exists (2/3)\n"
              "filmcomp: warning: something\n"
              "frame 1006 done in 0.0 s (3/3)\n");
}

TEST(Progress, NoneModeWritesOnlyMessages) {
    Captured out;
    {
        ShotProgress shot(ProgressMode::None, 1, out.file());
        shot.startFrame(1);
        shot.update(0.7);
        shot.finishFrame(1);
        EXPECT_EQ(out.text(), "");
        shot.message("filmcomp: warning: something");
    }
    EXPECT_EQ(out.text(), "filmcomp: warning: something\n");
}

namespace {

std::string fileText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

size_t barsDrawn(const std::string& text) { return size_t(std::count(text.begin(), text.end(), '%')); }

// Waits (ten seconds at most, for loaded machines) until the bar was drawn `draws` times.
size_t awaitBars(const std::string& path, size_t draws) {
    for (int tries = 0; tries < 200 && barsDrawn(fileText(path)) < draws; ++tries)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return barsDrawn(fileText(path));
}

}  // namespace

// A smaller fraction after a larger one (which the engine never sends, but another caller
// might) leaves the bar where it was.
TEST(Progress, BarNeverShowsASmallerPercentage) {
    TempDir dir;
    const std::string path = dir.file("stderr");
    std::FILE* out = std::fopen(path.c_str(), "w");
    ASSERT_NE(out, nullptr);
    {
        ShotProgress shot(ProgressMode::Bar, 2, out);
        shot.startFrame(7);
        shot.update(0.5);
        const size_t drawn = awaitBars(path, 1);
        shot.update(0.3);
        awaitBars(path, drawn + 2);
    }
    std::fclose(out);
    const std::string text = fileText(path);
    std::vector<int> percents;
    const std::regex percent("(\\d+)%");
    for (std::sregex_iterator it(text.begin(), text.end(), percent), end; it != end; ++it)
        percents.push_back(std::stoi((*it)[1]));
    ASSERT_GE(percents.size(), 2u);
    for (int p : percents) EXPECT_EQ(p, 25);  // half of the first of two frames
    EXPECT_NE(text.find("frame 7 (1/2)"), std::string::npos);
    EXPECT_TRUE(std::regex_search(text, std::regex("\r +\r$")));  // erased at the end
}
