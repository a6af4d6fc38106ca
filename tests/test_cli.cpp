// The command line as users meet it: exit codes, messages, --stats, --set, validate, graph, nodes.
#include "tests/cli_harness.h"
#include "tests/test_util.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

using filmcomp::testing::TempDir;
using ::testing::HasSubstr;

namespace {

using filmcomp::testing::CliJob;
using filmcomp::testing::CliResult;

CliResult run(const std::string& args) { return filmcomp::testing::runCli(std::filesystem::current_path(), args); }

CliJob job(const std::filesystem::path& cwd, const std::string& args) { return {cwd, args, ""}; }

std::string writeFile(const TempDir& dir, const std::string& name, const std::string& text) {
    const std::string path = dir.file(name);
    std::ofstream(path) << text;
    return path;
}

std::string readFile(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

const char* kScene = R"(filmcomp: 1
nodes:
  - {id: plate, type: Checkerboard, size: [96, 64], square: 8}
  - {id: graded, type: Grade, in: plate, gain: 2}
  - {id: unused, type: Grade, in: plate, gain: 3}
  - {id: out, type: Write, in: graded, file: out/graded.exr}
)";

TEST(Cli, HelpAndNoArguments) {
    EXPECT_EQ(run("--help").status, 0);
    EXPECT_THAT(run("--help").out, HasSubstr("filmcomp render SCENE"));
    EXPECT_EQ(run("").status, 2);
    EXPECT_EQ(run("frobnicate x.yaml").status, 2);
    EXPECT_EQ(run("render").status, 2);
}

TEST(Cli, BadOptionsAreUsageErrors) {
    TempDir dir;
    const std::string scene = writeFile(dir, "s.yaml", kScene);
    EXPECT_EQ(run("render " + scene + " --threads lots").status, 2);
    EXPECT_EQ(run("render " + scene + " --tile-size 3").status, 2);
    EXPECT_EQ(run("render " + scene + " --set nodot").status, 2);
    EXPECT_EQ(run("render " + scene + " --bogus").status, 2);
}

TEST(Cli, RenderWritesOutputAndStats) {
    TempDir dir;
    const std::string scene = writeFile(dir, "s.yaml", kScene);
    const CliResult r = run("render " + scene + " --quiet --stats " + dir.file("stats.json"));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(std::filesystem::exists(dir.file("out/graded.exr")));
    const std::string stats = readFile(dir.file("stats.json"));
    EXPECT_THAT(stats, HasSubstr("\"graded\": {\"tiles\": 1, \"skipped_tiles\": 0"));
    EXPECT_THAT(stats, HasSubstr("\"unused\": {\"tiles\": 0, \"skipped_tiles\": 0"));
    EXPECT_THAT(stats, HasSubstr("\"seconds\": "));
}

TEST(Cli, ErrorsNameFileLineAndExitWithOne) {
    TempDir dir;
    const std::string scene = writeFile(dir, "bad.yaml", "filmcomp: 1\nnodes:\n  - {id: a, type: Grade, in: ghost}\n");
    const CliResult r = run("render " + scene);
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.out, HasSubstr("bad.yaml:3:30: node 'a': input 'in' names unknown node 'ghost'"));
    EXPECT_EQ(run("validate " + scene).status, 1);
    EXPECT_EQ(run("render " + dir.file("missing.yaml")).status, 1);
}

TEST(Cli, SetOverridesAParameter) {
    TempDir dir;
    const std::string scene = writeFile(dir, "s.yaml", kScene);
    // A path typed on the command line is relative to where it was typed, not to the scene.
    std::filesystem::create_directories(dir.file("out"));
    const CliResult set = filmcomp::testing::runCli(dir.file("out"), "render " + scene + " --quiet --set out.file=other.exr");
    ASSERT_EQ(set.status, 0) << set.out;
    EXPECT_TRUE(std::filesystem::exists(dir.file("out/other.exr")));
    EXPECT_FALSE(std::filesystem::exists(dir.file("other.exr")));
    EXPECT_FALSE(std::filesystem::exists(dir.file("out/graded.exr")));
    const CliResult bad = run("render " + scene + " --set graded.gain=much");
    EXPECT_EQ(bad.status, 1);
    EXPECT_THAT(bad.out, HasSubstr("--set graded.gain"));
}

// What render would refuse to write, validate refuses too, with the same line: pointing at the
// Write's file.
TEST(Cli, ValidateFindsOutputsThatCannotBeWritten) {
    TempDir dir;
    writeFile(dir, "notes.txt", "a file, not a folder\n");
    std::filesystem::create_directories(dir.file("folder.exr"));
    auto writing = [&](const std::string& name, const std::string& file, const std::string& more = "") {
        return writeFile(dir, name,
                         "filmcomp: 1\nnodes:\n  - {id: plate, type: Checkerboard, size: [8, 8]}\n"
                         "  - {id: out, type: Write, in: plate, file: " + file + more + "}\n");
    };
    const std::vector<std::pair<std::string, std::string>> cases = {
        {writing("under_file.yaml", "notes.txt/sub/out.exr"),
         "under_file.yaml:4:45: node 'out': cannot write '" + dir.file("notes.txt/sub/out.exr") +
             "': Not a directory ('" + dir.file("notes.txt") + "' is not a folder)"},
        {writing("over_folder.yaml", "folder.exr"),
         "over_folder.yaml:4:45: node 'out': cannot write '" + dir.file("folder.exr") + "': Is a directory"},
        {writing("png.yaml", "out.png", ", channels: [R, G]"), "png.yaml:4:64: node 'out': PNG files hold RGB"},
    };
    std::vector<CliJob> jobs;
    for (const auto& [scene, said] : cases)
        for (const char* command : {"validate ", "render --quiet "}) jobs.push_back(job(dir.path(), command + scene));
    const std::vector<CliResult> r = filmcomp::testing::runConcurrently(jobs);
    for (size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(cases[i].first);
        EXPECT_EQ(r[2 * i].status, 1);
        EXPECT_THAT(r[2 * i].out, HasSubstr(cases[i].second));
        EXPECT_EQ(r[2 * i].out, r[2 * i + 1].out);  // render's error, word for word
    }
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.png")));
}

TEST(Cli, ValidateGraphAndNodes) {
    TempDir dir;
    const std::string scene = writeFile(dir, "s.yaml", kScene);
    EXPECT_EQ(run("validate " + scene).status, 0);
    const CliResult g = run("graph " + scene);
    EXPECT_EQ(g.status, 0);
    EXPECT_THAT(g.out, HasSubstr("digraph"));
    EXPECT_THAT(g.out, HasSubstr("\"plate\" -> \"graded\""));
    const CliResult n = run("nodes");
    EXPECT_EQ(n.status, 0);
    for (const char* type : {"Read", "Write", "ColorSpace", "Constant", "Checkerboard", "Grade", "Merge", "Crop",
                             "Shuffle", "ToFilmSpace", "Defocus", "FromFilmSpace"})
        EXPECT_THAT(n.out, HasSubstr(std::string(type) + "\n")) << type;
}

TEST(Cli, ValidateFindsMissingInputFiles) {
    TempDir dir;
    const std::string scene = writeFile(dir, "s.yaml",
                                        "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: nothere.exr}\n"
                                        "  - {id: out, type: Write, in: plate, file: o.exr}\n");
    const CliResult r = run("validate " + scene);
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.out, HasSubstr("node 'plate'"));
    EXPECT_THAT(r.out, HasSubstr("nothere.exr"));
}

}  // namespace
