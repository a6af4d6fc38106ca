// Frame lists ("1001-1100x2") and frame-numbered file names ("shot.####.exr").
#include <filmcomp/frames.h>

#include "tests/test_util.h"

#include <fstream>
#include <limits>

using filmcomp::framesOnDisk;
using filmcomp::frameFile;
using filmcomp::hasFramePattern;
using filmcomp::parseFrames;
using filmcomp::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

namespace {

// The message parseFrames throws for `list`, or "" when it parses.
std::string listError(const std::string& list) {
    try {
        parseFrames(list);
    } catch (const filmcomp::Error& e) {
        return e.message();
    }
    return "";
}

void touch(const TempDir& dir, const std::string& name) { std::ofstream(dir.file(name)) << "x"; }

TEST(Frames, SingleFrame) { EXPECT_THAT(parseFrames("7"), ElementsAre(7)); }

TEST(Frames, Range) { EXPECT_THAT(parseFrames("1001-1005"), ElementsAre(1001, 1002, 1003, 1004, 1005)); }

TEST(Frames, RangeOfOneFrame) { EXPECT_THAT(parseFrames("5-5"), ElementsAre(5)); }

TEST(Frames, RangeWithStepStopsAtOrBeforeTheEnd) {
    EXPECT_THAT(parseFrames("1-10x2"), ElementsAre(1, 3, 5, 7, 9));
    EXPECT_THAT(parseFrames("1-10x3"), ElementsAre(1, 4, 7, 10));
    EXPECT_THAT(parseFrames("1-3x100"), ElementsAre(1));
}

TEST(Frames, ItemsKeepTheOrderWritten) {
    EXPECT_THAT(parseFrames("9,1,5"), ElementsAre(9, 1, 5));
    EXPECT_THAT(parseFrames("1001-1003,1020"), ElementsAre(1001, 1002, 1003, 1020));
}

TEST(Frames, NegativeFrames) {
    EXPECT_THAT(parseFrames("-5--1"), ElementsAre(-5, -4, -3, -2, -1));
    EXPECT_THAT(parseFrames("-3-3"), ElementsAre(-3, -2, -1, 0, 1, 2, 3));
    EXPECT_THAT(parseFrames("-2"), ElementsAre(-2));
    EXPECT_THAT(parseFrames("-6--1x2"), ElementsAre(-6, -4, -2));
}

TEST(Frames, SpacesAroundItems) { EXPECT_THAT(parseFrames("  1 , 3-4\t,\t10 "), ElementsAre(1, 3, 4, 10)); }

TEST(Frames, TheLimitsOfInt) {
    EXPECT_THAT(parseFrames("2147483646-2147483647"), ElementsAre(2147483646, 2147483647));
    EXPECT_THAT(parseFrames("-2147483648"), ElementsAre(std::numeric_limits<int>::min()));
    // The step would carry the next frame past INT_MAX.
    EXPECT_THAT(parseFrames("2147483640-2147483647x5"), ElementsAre(2147483640, 2147483645));
}

TEST(Frames, EmptyListOrItem) {
    EXPECT_EQ(listError(""), "frame list '': the list is empty");
    EXPECT_EQ(listError("   "), "frame list '   ': the list is empty");
    EXPECT_EQ(listError("1,,2"), "frame list '1,,2': an item is empty");
    EXPECT_EQ(listError("1, ,2"), "frame list '1, ,2': an item is empty");
    EXPECT_EQ(listError("1,"), "frame list '1,': an item is empty");
    EXPECT_EQ(listError(",1"), "frame list ',1': an item is empty");
}

TEST(Frames, EndBeforeStart) {
    EXPECT_EQ(listError("10-1"), "frame list '10-1': the range '10-1' ends before it starts");
    EXPECT_EQ(listError("1, -1--5"), "frame list '1, -1--5': the range '-1--5' ends before it starts");
}

TEST(Frames, NotWholeNumbers) {
    for (const char* item : {"1-x", "1.5", "x", "1-", "-", "+3", "1-10x", "1-10x2x3", "1-2-3", "5x2", "1 - 3", "0x10",
                             "1-10x1.5", "١"})
        EXPECT_EQ(listError(std::string("2,") + item),
                  std::string("frame list '2,") + item + "': the item '" + item +
                      "' is not a frame N or a range A-B or A-BxS of whole numbers")
            << item;
}

TEST(Frames, StepBelowOne) {
    EXPECT_EQ(listError("1-10x0"), "frame list '1-10x0': the range '1-10x0' has a step below 1");
    EXPECT_EQ(listError("1-10x-2"), "frame list '1-10x-2': the range '1-10x-2' has a step below 1");
}

TEST(Frames, NumbersBeyondInt) {
    for (const char* list : {"2147483648", "-2147483649", "1-99999999999", "1-10x99999999999"})
        EXPECT_EQ(listError(list), std::string("frame list '") + list + "': the item '" + list +
                                       "' has a number too large for a frame")
            << list;
}

TEST(Frames, FrameListedTwice) {
    EXPECT_EQ(listError("1-5,3"), "frame list '1-5,3': frame 3 is listed twice");
    EXPECT_EQ(listError("7,7"), "frame list '7,7': frame 7 is listed twice");
    EXPECT_EQ(listError("1-10x2,2-10x3"), "frame list '1-10x2,2-10x3': frame 5 is listed twice");
}

TEST(Frames, AtMostMaxFrames) {
    EXPECT_EQ(parseFrames("1-1000000").size(), filmcomp::kMaxFrames);
    EXPECT_EQ(listError("0-1000000"), "frame list '0-1000000': more than 1000000 frames");
    EXPECT_EQ(listError("1-600000,600001-1200000"),
              "frame list '1-600000,600001-1200000': more than 1000000 frames");
}

TEST(Frames, HugeRangeIsRefusedWithoutExpanding) {
    // Expanding this would take 16 GiB; the count alone refuses it.
    EXPECT_EQ(listError("-2147483648-2147483647"), "frame list '-2147483648-2147483647': more than 1000000 frames");
    EXPECT_EQ(listError("-2147483648-2147483647x4096"),
              "frame list '-2147483648-2147483647x4096': more than 1000000 frames");
}

TEST(FramePattern, Hashes) {
    EXPECT_EQ(frameFile("shot.####.exr", 1001), "shot.1001.exr");
    EXPECT_EQ(frameFile("shot.####.exr", 7), "shot.0007.exr");
    EXPECT_EQ(frameFile("shot.####.exr", 123456), "shot.123456.exr");
    EXPECT_EQ(frameFile("shot.#.exr", 7), "shot.7.exr");
    EXPECT_EQ(frameFile("shot.#.exr", 1234), "shot.1234.exr");
}

TEST(FramePattern, AtSigns) {
    EXPECT_EQ(frameFile("shot.@@@.exr", 5), "shot.005.exr");
    EXPECT_EQ(frameFile("shot.@.exr", 50), "shot.50.exr");
}

TEST(FramePattern, Printf) {
    EXPECT_EQ(frameFile("shot.%04d.exr", 5), "shot.0005.exr");
    EXPECT_EQ(frameFile("shot.%d.exr", 5), "shot.5.exr");
    EXPECT_EQ(frameFile("shot.%0d.exr", 5), "shot.5.exr");
    EXPECT_EQ(frameFile("shot.%012d.exr", 5), "shot.000000000005.exr");
}

TEST(FramePattern, OtherPercentSequencesStay) {
    for (const char* path : {"100%.exr", "a%4d.exr", "a%s.exr", "a%0x.exr", "a%0.exr", "a%", "a%05", "a%0256d"}) {
        EXPECT_EQ(frameFile(path, 5), path);
        EXPECT_FALSE(hasFramePattern(path)) << path;
    }
    EXPECT_EQ(frameFile("a%0255d", 5), "a" + std::string(254, '0') + "5");
}

TEST(FramePattern, Houdini) {
    EXPECT_EQ(frameFile("shot.$F.exr", 5), "shot.5.exr");
    EXPECT_EQ(frameFile("shot.$F4.exr", 5), "shot.0005.exr");
    EXPECT_EQ(frameFile("shot.$F9", 5), "shot.000000005");
    EXPECT_EQ(frameFile("shot$F", 5), "shot5");
}

TEST(FramePattern, OtherHoudiniVariablesStay) {
    for (const char* path : {"$FF.exr", "$FPS.exr", "$F12.exr", "$F0.exr", "$F4_x.exr", "$f4.exr", "$.exr", "a$"}) {
        EXPECT_EQ(frameFile(path, 5), path);
        EXPECT_FALSE(hasFramePattern(path)) << path;
    }
}

TEST(FramePattern, NegativeFramesArePaddedAsPrintfPads) {
    EXPECT_EQ(frameFile("s.####.exr", -5), "s.-005.exr");
    EXPECT_EQ(frameFile("s.%04d.exr", -5), "s.-005.exr");
    EXPECT_EQ(frameFile("s.$F4.exr", -12345), "s.-12345.exr");
    EXPECT_EQ(frameFile("s.#.exr", -5), "s.-5.exr");
    EXPECT_EQ(frameFile("s.##.exr", -5), "s.-5.exr");
    EXPECT_EQ(frameFile("s.%d.exr", std::numeric_limits<int>::min()), "s.-2147483648.exr");
}

TEST(FramePattern, EveryPatternIsReplaced) {
    EXPECT_EQ(frameFile("shot.%04d.$F.##.exr", 7), "shot.0007.7.07.exr");
    EXPECT_EQ(frameFile("a##-@@@", 3), "a03-003");
    // Runs of different characters are different patterns.
    EXPECT_EQ(frameFile("##@@", 3), "0303");
}

TEST(FramePattern, LongHashRunsPad) { EXPECT_EQ(frameFile(std::string(300, '#'), 42), std::string(298, '0') + "42"); }

TEST(FramePattern, PathWithoutPatternIsUnchanged) {
    for (const char* path : {"", "shot.exr", "/plates/a-b_c.1001.exr", "50%", "$HOME/x.exr"}) {
        EXPECT_EQ(frameFile(path, 12), path);
        EXPECT_FALSE(hasFramePattern(path)) << path;
    }
}

TEST(FramePattern, HasFramePatternForEverySpelling) {
    for (const char* path : {"#", "@", "a.####.exr", "a.@@@@.exr", "%d", "a.%04d.exr", "$F", "a.$F4.exr", "dir/a#.exr"}) {
        EXPECT_TRUE(hasFramePattern(path)) << path;
        EXPECT_NE(frameFile(path, 1), path) << path;
    }
}

TEST(FramePattern, FramesOnDiskAscendingAndPaddingMustMatch) {
    TempDir dir;
    for (const char* name : {"s.1001.exr", "s.0007.exr", "s.-005.exr", "s.0099.exr",
                             "s.7.exr", "s.00007.exr", "s.abcd.exr", "s.1002.exr.tmp", "t.0001.exr", "s.1003.jpg"})
        touch(dir, name);
    std::filesystem::create_directory(dir.path() / "s.0002.exr");  // a folder is listed too, by name
    EXPECT_THAT(framesOnDisk(dir.file("s.####.exr")), ElementsAre(-5, 2, 7, 99, 1001));
}

TEST(FramePattern, FramesOnDiskLongerThanThePadding) {
    TempDir dir;
    for (const char* name : {"s.12345.exr", "s.01234.exr", "s.99.exr"}) touch(dir, name);
    EXPECT_THAT(framesOnDisk(dir.file("s.####.exr")), ElementsAre(12345));
    EXPECT_THAT(framesOnDisk(dir.file("s.#.exr")), ElementsAre(99, 12345));
}

TEST(FramePattern, FramesOnDiskWithADigitAfterThePattern) {
    TempDir dir;
    for (const char* name : {"s10.exr", "s120.exr", "s1230.exr", "s12.exr"}) touch(dir, name);
    EXPECT_THAT(framesOnDisk(dir.file("s%d0.exr")), ElementsAre(1, 12, 123));
}

TEST(FramePattern, FramesOnDiskWithSeveralPatterns) {
    TempDir dir;
    for (const char* name : {"s.0007.7.exr", "s.0008.9.exr", "s.0010.10.exr"}) touch(dir, name);
    EXPECT_THAT(framesOnDisk(dir.file("s.####.$F.exr")), ElementsAre(7, 10));
}

TEST(FramePattern, FramesOnDiskIgnoresNumbersBeyondInt) {
    TempDir dir;
    for (const char* name : {"s.99999999999.exr", "s.2147483647.exr"}) touch(dir, name);
    EXPECT_THAT(framesOnDisk(dir.file("s.%d.exr")), ElementsAre(2147483647));
}

TEST(FramePattern, FramesOnDiskInTheCurrentFolder) {
    TempDir dir;
    touch(dir, "cwd.0003.exr");
    const std::filesystem::path before = std::filesystem::current_path();
    std::filesystem::current_path(dir.path());
    const std::vector<int> frames = framesOnDisk("cwd.####.exr");
    std::filesystem::current_path(before);
    EXPECT_THAT(frames, ElementsAre(3));
}

TEST(FramePattern, FoldersAreNeverSequences) {
    for (const char* path : {"user@host/plate.exr", "take#2/plate.exr", "a%04d/$F4/plate.exr"}) {
        EXPECT_FALSE(hasFramePattern(path)) << path;
        EXPECT_EQ(frameFile(path, 7), path);
    }
    EXPECT_EQ(frameFile("user@host/take#2/plate.####.exr", 7), "user@host/take#2/plate.0007.exr");
}

TEST(FramePattern, FramesOnDiskNeedsThePatternInTheName) {
    TempDir dir;
    std::filesystem::create_directory(dir.path() / "v##");
    touch(dir, "v##/s.exr");
    touch(dir, "v##/s.03.exr");
    touch(dir, "s.exr");
    EXPECT_THAT(framesOnDisk(dir.file("v##/s.exr")), IsEmpty());
    EXPECT_THAT(framesOnDisk(dir.file("v##/s.##.exr")), ::testing::ElementsAre(3)) << "a folder called v## is a folder";
    EXPECT_THAT(framesOnDisk(dir.file("s.exr")), IsEmpty());
    EXPECT_THAT(framesOnDisk(dir.path().string() + "/"), IsEmpty());
    EXPECT_THAT(framesOnDisk(""), IsEmpty());
}

TEST(FramePattern, FramesOnDiskOfAMissingOrUnreadableFolder) {
    TempDir dir;
    EXPECT_THAT(framesOnDisk(dir.file("missing/s.####.exr")), IsEmpty());
    touch(dir, "file");
    EXPECT_THAT(framesOnDisk(dir.file("file/s.####.exr")), IsEmpty());
    EXPECT_THAT(framesOnDisk(dir.file("s.####.exr")), IsEmpty());
}

}  // namespace
