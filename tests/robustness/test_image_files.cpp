// Red team, image files (issue 9): hostile files given to Read and to Defocus's aperture image,
// through the real command line. A broken file is one clean error line (no chatter from the
// image libraries), a file that is not a regular file is refused before anything opens it (no
// hang), running out of descriptors says so, and tiled, multi-part and MIP-mapped files render.
// Nothing may crash, and the folder stays as it was unless the render was meant to succeed.
#include "tests/robustness/robustness_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using filmcomp::testing::CliResult;
using filmcomp::testing::readBytes;
using namespace filmcomp::testing::robustness;

// plate.exr-sized noise (incompressible, so that a cut really loses pixels) in any format OIIO
// writes, tiled when tile > 0.
std::string noiseImage(const std::string& extension, OIIO::TypeDesc type, int tile = 0, int width = 64,
                       int height = 48) {
    filmcomp::testing::TempDir tmp;
    OIIO::ImageSpec spec(width, height, 3, type);
    spec.tile_width = spec.tile_height = tile;
    OIIO::ImageBuf buf(spec);
    OIIO::ImageBufAlgo::noise(buf, "uniform", 0.f, 1.f, false, 3);
    const std::string file = tmp.file("noise." + extension);
    if (!buf.write(file)) throw std::runtime_error(buf.geterror());
    return readBytes(file);
}

std::string readScene(const std::string& file) {
    return sceneHeader() + "  - {id: plate, type: Read, file: " + file + "}\n" +
           "  - {id: out, type: Write, in: plate, file: out.exr}\n";
}

std::string apertureScene(const std::string& file) {
    return sceneHeader() + "  - {id: plate, type: Read, file: plate.exr}\n" +
           "  - {id: blur, type: Defocus, in: plate, size: 5, aperture: {image: " + file + "}}\n" +
           "  - {id: out, type: Write, in: blur, file: out.exr}\n";
}

// Renders `scene` in `f` (prepared by the caller); expects one clean error line with
// `substrings` and the folder untouched.
void expectRefusedIn(RobustFolder& f, const std::string& scene, const std::vector<std::string>& substrings,
                     int timeoutSeconds = 10) {
    f.scene(scene);
    const CliResult r = f.run("render scene.yaml", timeoutSeconds);
    EXPECT_TRUE(cleanFailure(r, substrings));
    EXPECT_TRUE(f.untouched());
}

// The same in a fresh folder holding `bytes` as `file`, whose name the error must contain.
void expectRefused(const std::string& file, const std::string& bytes, const std::string& scene,
                   std::vector<std::string> substrings) {
    RobustFolder f;
    f.write(file, bytes);
    substrings.push_back(file);
    expectRefusedIn(f, scene, substrings, 30);
}

void expectReadRefused(const std::string& file, const std::string& bytes, const std::vector<std::string>& substrings) {
    expectRefused(file, bytes, readScene(file), substrings);
}

uint32_t crc32(const uint8_t* data, size_t n) {
    uint32_t crc = 0xffffffffu;
    for (size_t i = 0; i < n; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

void putBigEndian(std::string& s, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) s[at + size_t(i)] = char((v >> (24 - 8 * i)) & 0xff);
}

// The PNG with its header (IHDR, the first chunk) claiming width x height, checksum fixed.
std::string pngClaiming(std::string png, uint32_t width, uint32_t height) {
    putBigEndian(png, 16, width);
    putBigEndian(png, 20, height);
    putBigEndian(png, 29, crc32(reinterpret_cast<const uint8_t*>(png.data()) + 12, 17));
    return png;
}

// The little-endian TIFF with its first directory's ImageWidth and ImageLength (SHORT or LONG)
// set to width x height.
std::string tiffClaiming(std::string tiff, uint16_t width, uint16_t height) {
    auto u16 = [&](size_t at) { return uint16_t(uint8_t(tiff[at]) | uint8_t(tiff[at + 1]) << 8); };
    if (tiff.compare(0, 2, "II") != 0) throw std::runtime_error("not a little-endian TIFF");
    uint32_t ifd = 0;
    std::memcpy(&ifd, &tiff[4], 4);
    for (uint16_t i = 0, n = u16(ifd); i < n; ++i) {
        const size_t entry = ifd + 2 + 12 * size_t(i);
        const uint16_t tag = u16(entry);
        if (tag != 256 && tag != 257) continue;
        const uint32_t value = tag == 256 ? width : height;  // SHORT or LONG: low bytes first
        std::memset(&tiff[entry + 8], 0, 4);
        std::memcpy(&tiff[entry + 8], &value, u16(entry + 2) == 3 ? 2 : 4);
    }
    return tiff;
}

// The pixels of an image file as stored, as floats.
std::vector<float> pixelsOf(const std::string& path) {
    OIIO::ImageBuf buf(path);
    std::vector<float> px(size_t(buf.spec().image_pixels()) * size_t(buf.nchannels()));
    if (!buf.get_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, px.data())) ADD_FAILURE() << buf.geterror();
    return px;
}

// An RLE-compressed SGI image (OIIO 2.4 writes SGI uncompressed only) of width x height x
// channels values v = (7x + 3y + 50c) mod 256 (16-bit: v * 257), each row one literal run per
// 127 values then a 0 count, rows in the file in table order. The first row's table entries
// are at 512 + 4 * 0 (start) and 512 + 4 * height * channels (length).
std::string sgiRle(int width, int height, int channels, int bytesPerValue) {
    const size_t entries = size_t(height) * size_t(channels);
    std::string file(512 + 8 * entries, '\0');
    auto put16 = [&](size_t at, unsigned v) {
        file[at] = char(v >> 8);
        file[at + 1] = char(v & 0xff);
    };
    put16(0, 474);
    file[2] = 1;  // RLE
    file[3] = char(bytesPerValue);
    put16(4, channels == 1 ? 2 : 3);
    put16(6, unsigned(width));
    put16(8, unsigned(height));
    put16(10, unsigned(channels));
    put16(16, bytesPerValue == 1 ? 255 : 65535);  // pixmax (big-endian int32, low half)
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < height; ++y) {
            std::string row;
            auto word = [&](unsigned v) {
                if (bytesPerValue == 2) row += char(v >> 8);
                row += char(v & 0xff);
            };
            for (int x = 0; x < width; x += 127) {
                const int run = std::min(127, width - x);
                word(0x80u | unsigned(run));
                for (int i = x; i < x + run; ++i) {
                    const unsigned v = unsigned(7 * i + 3 * y + 50 * c) % 256;
                    word(bytesPerValue == 1 ? v : v * 257);
                }
            }
            word(0);
            const size_t entry = size_t(y) + size_t(c) * size_t(height);
            putBigEndian(file, 512 + 4 * entry, uint32_t(file.size()));
            putBigEndian(file, 512 + 4 * (entries + entry), uint32_t(row.size()));
            file += row;
        }
    return file;
}

// --- Broken files ---------------------------------------------------------------------------

TEST(RobustImageFiles, TruncatedPngIsOneLineWithoutLibpngChatter) {
    const std::string png = noiseImage("png", OIIO::TypeDesc::UINT8);
    expectReadRefused("cut.png", png.substr(0, png.size() / 2), {"cannot read 'cut.png'", "PNG read error"});
}

TEST(RobustImageFiles, PngCutInsideItsHeader) {
    expectReadRefused("header.png", noiseImage("png", OIIO::TypeDesc::UINT8).substr(0, 30),
                      {"cannot read 'header.png'", "IHDR"});
}

TEST(RobustImageFiles, CorruptPngData) {
    std::string png = noiseImage("png", OIIO::TypeDesc::UINT8);
    for (size_t i = png.size() / 3; i < png.size() * 2 / 3; i += 97) png[i] = char(png[i] ^ 0x5a);
    expectReadRefused("corrupt.png", png, {"cannot read 'corrupt.png'"});
}

TEST(RobustImageFiles, TruncatedExrPixels) {
    const std::string exr = noiseImage("exr", OIIO::TypeDesc::HALF);
    expectReadRefused("cut.exr", exr.substr(0, exr.size() * 2 / 3), {"cannot read 'cut.exr'"});
}

TEST(RobustImageFiles, TruncatedTiledExr) {
    const std::string exr = noiseImage("exr", OIIO::TypeDesc::HALF, 16);
    expectReadRefused("cut.exr", exr.substr(0, exr.size() * 2 / 3), {"cannot read 'cut.exr'"});
}

TEST(RobustImageFiles, CorruptExrHeader) {
    std::string exr = noiseImage("exr", OIIO::TypeDesc::HALF);
    for (size_t i = 8; i < 200 && i < exr.size(); i += 7) exr[i] = char(exr[i] ^ 0xff);
    expectReadRefused("corrupt.exr", exr, {"cannot read 'corrupt.exr'"});
}

TEST(RobustImageFiles, TruncatedTiff) {
    const std::string tif = noiseImage("tif", OIIO::TypeDesc::UINT16);
    expectReadRefused("cut.tif", tif.substr(0, tif.size() / 2), {"cannot read 'cut.tif'"});
}

TEST(RobustImageFiles, TruncatedTiledTiff) {
    const std::string tif = noiseImage("tif", OIIO::TypeDesc::UINT16, 16);
    expectReadRefused("cut.tif", tif.substr(0, tif.size() / 2), {"cannot read 'cut.tif'"});
}

TEST(RobustImageFiles, TruncatedJpegRendersGreyOrFailsInOneLine) {
    // libjpeg completes a cut file with grey and a warning: either outcome is fair, chatter is not.
    RobustFolder f;
    const std::string jpg = noiseImage("jpg", OIIO::TypeDesc::UINT8);
    f.write("cut.jpg", jpg.substr(0, jpg.size() / 2));
    f.scene(readScene("cut.jpg"));
    const CliResult r = f.run("render scene.yaml --quiet", 30);
    EXPECT_TRUE(succeededOrCleanFailure(r, {"cut.jpg"}));
    if (r.status == 0) {
        EXPECT_EQ(r.out, "") << "a successful quiet render prints nothing";
    }
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

TEST(RobustImageFiles, CorruptJpeg) {
    std::string jpg = noiseImage("jpg", OIIO::TypeDesc::UINT8);
    for (size_t i = 2; i < 400 && i < jpg.size(); i += 5) jpg[i] = char(jpg[i] ^ 0x33);
    expectReadRefused("corrupt.jpg", jpg, {"cannot read 'corrupt.jpg'"});
}

// OIIO 2.4's SGI reader reads and writes outside its buffers on these (scripts/fuzz.sh found
// the first: a zsize of 0 leaves its RLE offset table empty); nodes/image_file_guard.cpp refuses
// them before OIIO opens the file, whatever its name.
TEST(RobustImageFiles, DamagedSgiFilesAreRefusedBeforeOiioReadsThem) {
    const std::string rgb = sgiRle(9, 5, 3, 1), wide = sgiRle(9, 5, 1, 2);
    const size_t firstLength = 512 + 4 * 15;
    struct Damage {
        const char* what;
        std::string bytes;
        const char* says;
    };
    std::vector<Damage> damages;
    std::string noChannels = rgb;
    noChannels[4] = 0, noChannels[5] = 2, noChannels[10] = 0, noChannels[11] = 0;  // dimension 2, zsize 0
    damages.push_back({"an empty offset table", noChannels, "offset table is smaller than the image"});
    std::string longRun = rgb;
    longRun[size_t(uint8_t(rgb[512 + 1]) << 16 | uint8_t(rgb[512 + 2]) << 8 | uint8_t(rgb[512 + 3]))] = char(0x80 | 10);
    damages.push_back({"a run longer than the row", longRun, "corrupt SGI RLE data in row 0 of channel 0"});
    std::string oddLength = wide;
    oddLength[512 + 4 * 5 + 3] = char(oddLength[512 + 4 * 5 + 3] - 1);
    damages.push_back({"a 16-bit row of an odd byte count", oddLength, "corrupt SGI RLE data in row 0"});
    std::string threeBytes = rgb;
    threeBytes[2] = 0, threeBytes[3] = 3;
    damages.push_back({"3 bytes per channel", threeBytes, "SGI bytes per channel is 3"});
    std::string beyond = rgb;
    putBigEndian(beyond, firstLength, 1u << 20);
    damages.push_back({"a row beyond the end", beyond, "lies beyond the end of the file"});
    damages.push_back({"a header cut short", rgb.substr(0, 300), "SGI header cut short"});
    // 600 rows of 300 values laid over one another, each a valid row of its own: the data is
    // 900 one-value runs (count 1, value), row k starts at run k. Checked alone, they would read
    // 60 times the file.
    const size_t dataStart = 512 + 8 * 600;
    std::string overlapping = sgiRle(300, 200, 3, 1).substr(0, dataStart);
    for (int run = 0; run < 900; ++run) overlapping += std::string("\x01\x40", 2);
    for (uint32_t entry = 0; entry < 600; ++entry) {
        putBigEndian(overlapping, 512 + 4 * entry, uint32_t(dataStart + 2 * entry));
        putBigEndian(overlapping, 512 + 4 * (600 + entry), 600);
    }
    damages.push_back({"rows laid over one another", overlapping, "SGI RLE rows overlap"});
    for (const Damage& d : damages)
        for (const char* name : {"damaged.sgi", "damaged.png"}) {
            SCOPED_TRACE(std::string(d.what) + " as " + name);
            expectReadRefused(name, d.bytes, {"cannot read", d.says});
        }
}

// A DPX header's pixel origin (x offset) is a 32-bit field: near 2^31 the window's far edge
// overflows an int (scripts/fuzz.sh found it in Read's first look at the file).
TEST(RobustImageFiles, WindowBeyondTheCoordinateRangeIsRefused) {
    std::string dpx = noiseImage("dpx", OIIO::TypeDesc::UINT8, 0, 6, 5);
    ASSERT_EQ(dpx.compare(0, 4, "XPDS"), 0) << "OIIO wrote a little-endian DPX";
    const uint32_t xOffset = 2147483000u;  // the orientation header's X offset, at byte 1408
    std::memcpy(&dpx[1408], &xOffset, 4);
    expectReadRefused("far.dpx", dpx, {"cannot read 'far.dpx'", "at 2147483000, 0", "beyond +-2^30 pixels"});
}

// OIIO 2.4 would try a file on every reader it has (PSD, RLA, FITS...), many of which trust
// their files: Read takes the formats a compositor works in, each by its magic number.
TEST(RobustImageFiles, FormatsOutsideTheReadSetAreRefusedByContent) {
    for (const char* extension : {"bmp", "gif", "tga", "ppm"}) {
        SCOPED_TRACE(extension);
        const std::string bytes = noiseImage(extension, OIIO::TypeDesc::UINT8, 0, 8, 6);
        expectReadRefused(std::string("plate.") + extension, bytes, {"cannot read", "not a file format filmcomp reads"});
        // A misleading name changes nothing.
        expectReadRefused("plate.exr", bytes, {"cannot read", "not a file format filmcomp reads"});
    }
}

TEST(RobustImageFiles, AFileReadsByItsContentWhateverItsName) {
    RobustFolder f;
    f.write("png.exr", noiseImage("png", OIIO::TypeDesc::UINT8, 0, 8, 6));
    f.scene(readScene("png.exr"));
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet", 30)));
}

// OIIO 2.4's DPX reader allocates a header's user-data size (gigabytes, several times over) and
// writes past one-channel 10-bit filled rows whose width is not a multiple of 3.
TEST(RobustImageFiles, DamagedDpxHeadersAreRefusedBeforeOiioReadsThem) {
    std::string dpx = noiseImage("dpx", OIIO::TypeDesc::UINT8, 0, 7, 5);
    ASSERT_EQ(dpx.compare(0, 4, "XPDS"), 0) << "OIIO wrote a little-endian DPX";
    auto put32 = [](std::string bytes, size_t at, uint32_t v) {
        std::memcpy(&bytes[at], &v, 4);
        return bytes;
    };
    auto put8 = [](std::string bytes, size_t at, uint8_t v) {
        bytes[at] = char(v);
        return bytes;
    };
    expectReadRefused("user.dpx", put32(dpx, 32, 0xF0000000u), {"claims 4026531840 bytes of user data"});
    // A width the file has no pixels for: OIIO's own error.
    expectReadRefused("wide.dpx", put32(dpx, 772, 1u << 21), {"cannot read 'wide.dpx'"});
    expectReadRefused("bits.dpx", put8(dpx, 780 + 23, 9), {"9-bit samples"});
    // Element 0 as one luma channel (descriptor 6), 10 bits, filled method A (packing 1).
    std::string filled = put8(put8(dpx, 780 + 20, 6), 780 + 23, 10);
    filled[780 + 24] = 1, filled[780 + 25] = 0;
    expectReadRefused("filled.dpx", filled, {"one-channel 10-bit filled, 7 pixels wide"});
    // Composite video (descriptor 9) is one channel too.
    expectReadRefused("video.dpx", put8(filled, 780 + 20, 9), {"one-channel 10-bit filled"});
    // 64-bit samples of a frame whose decode buffer's size overflows OIIO 2.4's 32-bit int.
    expectReadRefused("huge.dpx", put32(put32(put8(dpx, 780 + 23, 64), 772, 699051), 776, 256),
                      {"beyond the 2 GB OIIO 2.4 can address"});
}

TEST(RobustImageFiles, ZeroByteFiles) {
    for (const char* name : {"empty.png", "empty.exr", "empty.tif", "empty.jpg"}) {
        SCOPED_TRACE(name);
        expectReadRefused(name, "", {"cannot read"});
    }
}

TEST(RobustImageFiles, TextWithAnImageExtension) {
    for (const char* name : {"notes.png", "notes.exr", "notes.tif", "notes.jpg"}) {
        SCOPED_TRACE(name);
        expectReadRefused(name, "these are notes, not pixels\n", {"cannot read"});
    }
}

TEST(RobustImageFiles, PngHeaderClaiming60000x60000IsOverThePixelLimit) {
    expectReadRefused("huge.png", pngClaiming(noiseImage("png", OIIO::TypeDesc::UINT8), 60000, 60000),
                      {"node 'plate'", "pixels"});
}

TEST(RobustImageFiles, TiffHeaderClaiming60000x60000IsOverThePixelLimit) {
    expectReadRefused("huge.tif", tiffClaiming(noiseImage("tif", OIIO::TypeDesc::UINT8), 60000, 60000),
                      {"node 'plate'", "pixels"});
}

// --- Files that are not regular files -------------------------------------------------------

TEST(RobustImageFiles, FifoIsRefusedWithoutBlocking) {
    RobustFolder f;
    ASSERT_EQ(::mkfifo(f.path("pipe.exr").c_str(), 0644), 0);
    expectRefusedIn(f, readScene("pipe.exr"), {"cannot read 'pipe.exr'", "FIFO", "not a regular file"});
}

TEST(RobustImageFiles, DevicesAreRefusedWithoutReading) {
    for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
        SCOPED_TRACE(device);
        RobustFolder f;
        expectRefusedIn(f, readScene(device), {std::string("cannot read '") + device + "'", "character device"});
    }
}

TEST(RobustImageFiles, SymlinksToADeviceOrToNothingAreRefused) {
    const std::pair<const char*, const char*> links[] = {{"/dev/zero", "not a regular file"},
                                                         {"gone.exr", "symbolic link to a missing file"}};
    for (const auto& [target, why] : links) {
        SCOPED_TRACE(target);
        RobustFolder f;
        fs::create_symlink(target, f.path("link.exr"));
        expectRefusedIn(f, readScene("link.exr"), {"cannot read 'link.exr'", why});
    }
}

TEST(RobustImageFiles, DirectoryNamedLikeAnImage) {
    RobustFolder f;
    fs::create_directory(f.path("folder.exr"));
    expectRefusedIn(f, readScene("folder.exr"), {"cannot read 'folder.exr'", "directory"});
}

TEST(RobustImageFiles, SymlinkLoop) {
    // The loop lives outside the snapshotted folder, whose walk would trip over it.
    filmcomp::testing::TempDir loop;
    fs::create_symlink("b.exr", loop.path() / "a.exr");
    fs::create_symlink("a.exr", loop.path() / "b.exr");
    RobustFolder f;
    expectRefusedIn(f, readScene(loop.file("a.exr")),
                    {"cannot read '" + loop.file("a.exr") + "'", "symbolic links"});
}

TEST(RobustImageFiles, SymlinkToARegularFileRenders) {
    RobustFolder f;
    fs::create_symlink("plate.exr", f.path("link.exr"));
    f.scene(readScene("link.exr"));
    const CliResult r = f.run("render scene.yaml --quiet", 30);
    EXPECT_TRUE(succeeded(r));
    EXPECT_EQ(pixelsOf(f.path("out.exr").string()), pixelsOf(f.path("plate.exr").string()));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustImageFiles, FileWithoutReadPermission) {
    RobustFolder f;
    f.write("secret.exr", plateExrBytes());
    ASSERT_EQ(::chmod(f.path("secret.exr").c_str(), 0), 0);
    f.scene(readScene("secret.exr"));
    // Permissions do not stop root: then the CLI runs as nobody (the folder is world-readable).
    const std::optional<std::string> prefix = unprivilegedPrefix();
    if (!prefix) GTEST_SKIP() << "root, and user nobody cannot run this build (setpriv, folder permissions)";
    const CliResult r = f.run("render scene.yaml", 30, *prefix);
    EXPECT_TRUE(cleanFailure(r, {"cannot read 'secret.exr'", "permission denied"}));
    EXPECT_TRUE(f.untouched());
}

// --- Descriptors ----------------------------------------------------------------------------

TEST(RobustImageFiles, RunningOutOfDescriptorsSaysSo) {
    // UBSan checks a virtual call's object by writing its memory into a pipe: with no descriptor
    // left for the pipe it calls every such object invalid, so sanitizer builds cannot run this.
    if (kAsanBuild) GTEST_SKIP() << "UndefinedBehaviorSanitizer's vptr check needs spare descriptors";
    // Whichever file first meets the limit (the OCIO config, the plate) must say why in one
    // line; OIIO alone would call the plate "not an OpenEXR file". Some limit is met by the
    // plate. The shell keeps descriptors 3 to 9 open (its redirections need ten), so the CLI
    // starts with few to spare.
    bool plateMetTheLimit = false;
    for (int limit = 11; limit <= 24; ++limit) {
        SCOPED_TRACE("ulimit -n " + std::to_string(limit));
        RobustFolder f;
        f.scene(readScene("plate.exr"));
        const CliResult r = f.run("render scene.yaml --quiet", 30,
                                  "exec 3</dev/null 4</dev/null 5</dev/null 6</dev/null 7</dev/null 8</dev/null "
                                  "9</dev/null && ulimit -n " + std::to_string(limit) + " &&");
        // The shell or the loader itself found no descriptor: the CLI did not run.
        if (r.status == 2 || r.status == 127) continue;
        EXPECT_TRUE(succeededOrCleanFailure(r));
        EXPECT_EQ(r.out.find("not an OpenEXR file"), std::string::npos) << r.out;
        plateMetTheLimit |= r.out.find("cannot read 'plate.exr': too many open files (the limit is " +
                                       std::to_string(limit)) != std::string::npos;
        EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
        if (r.status == 0) break;
    }
    EXPECT_TRUE(plateMetTheLimit);
}

TEST(RobustImageFiles, ThreeHundredReadsOfATiledFileRenderWithSixtyFourDescriptors) {
    // Read holds its file open only while it decodes a band.
    RobustFolder f;
    f.write("tiled.exr", noiseImage("exr", OIIO::TypeDesc::HALF, 16));
    std::string text = sceneHeader() + "  - {id: r0, type: Read, file: tiled.exr}\n";
    std::string last = "r0";
    for (int i = 1; i < 300; ++i) {
        const std::string id = "r" + std::to_string(i), sum = "m" + std::to_string(i);
        text += "  - {id: " + id + ", type: Read, file: tiled.exr}\n";
        text += "  - {id: " + sum + ", type: Merge, in: " + last + ", b: " + id + ", operation: plus}\n";
        last = sum;
    }
    f.scene(text + "  - {id: out, type: Write, in: " + last + ", file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml --quiet --tile-size 16", 120, "ulimit -n 64 &&");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

// --- Files that must render -----------------------------------------------------------------

// Renders Read(file) -> out.exr with each option set; out.exr must hold the file's pixels.
void expectRendersExactly(RobustFolder& f, const std::string& file, const std::vector<float>& expected) {
    f.scene(readScene(file));
    for (const char* options : {" --tile-size 16", " --tile-size 40 --threads 1", " --tile-size 128"}) {
        SCOPED_TRACE(file + options);
        const CliResult r = f.run(std::string("render scene.yaml --quiet") + options, 60);
        EXPECT_TRUE(succeeded(r));
        EXPECT_EQ(pixelsOf(f.path("out.exr").string()), expected);
        EXPECT_TRUE(f.untouched({"work/out.exr"}));
    }
}

TEST(RobustImageFiles, TiledExrRendersAtEveryTileSize) {
    RobustFolder f;
    f.write("scanline.exr", noiseImage("exr", OIIO::TypeDesc::FLOAT, 0, 100, 70));
    for (int tile : {16, 32, 64}) {
        const std::string name = "tiled" + std::to_string(tile) + ".exr";
        f.write(name, noiseImage("exr", OIIO::TypeDesc::FLOAT, tile, 100, 70));
        expectRendersExactly(f, name, pixelsOf(f.path("scanline.exr").string()));
    }
}

TEST(RobustImageFiles, Tiled16BitTiffRenders) {
    RobustFolder f;
    f.write("tiled.tif", noiseImage("tif", OIIO::TypeDesc::UINT16, 32, 100, 70));
    f.scene(readScene("tiled.tif"));
    const CliResult r = f.run("render scene.yaml --quiet --tile-size 24", 60);
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustImageFiles, MultiPartExrRenders) {
    RobustFolder f;
    const std::string path = f.path("parts.exr").string();
    std::vector<OIIO::ImageSpec> parts(2, OIIO::ImageSpec(16, 16, 3, OIIO::TypeDesc::HALF));
    parts[0].attribute("oiio:subimagename", "beauty");
    parts[1].attribute("oiio:subimagename", "spec");
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, 2, parts.data())) << OIIO::geterror();
    const std::vector<float> px(16 * 16 * 3, 0.25f);
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->open(path, parts[1], OIIO::ImageOutput::AppendSubimage));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
    out.reset();
    f.scene(readScene("parts.exr"));
    const CliResult r = f.run("render scene.yaml --quiet", 30);
    EXPECT_TRUE(succeeded(r));
    EXPECT_EQ(OIIO::ImageBuf(f.path("out.exr").string()).nchannels(), 6);  // R, G, B, spec.R, spec.G, spec.B
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustImageFiles, MipMappedExrRendersItsTopLevel) {
    RobustFolder f;
    f.write("flat.exr", noiseImage("exr", OIIO::TypeDesc::FLOAT, 0, 64, 64));
    OIIO::ImageSpec config;
    config.tile_width = config.tile_height = 32;
    ASSERT_TRUE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, f.path("flat.exr").string(),
                                                 f.path("mip.exr").string(), config))
        << OIIO::geterror();
    expectRendersExactly(f, "mip.exr", pixelsOf(f.path("flat.exr").string()));
}

TEST(RobustImageFiles, RleSgiFilesRender) {
    RobustFolder f;
    for (int bytes : {1, 2}) {
        const std::string name = "rle" + std::to_string(bytes) + ".sgi";
        f.write(name, sgiRle(300, 7, 3, bytes));
        const std::vector<float> expected = pixelsOf(f.path(name).string());
        ASSERT_EQ(expected.size(), size_t(300 * 7 * 3));
        // Row 0 of the image is the file's last row (SGI stores bottom-up): v(x = 1, y = 6, c = 2).
        EXPECT_FLOAT_EQ(expected[3 + 2], float((7 + 18 + 100) % 256) / 255.f);
        // As stored: an 8/16-bit file would otherwise be decoded from its display encoding. One
        // output name per file: OIIO's image cache (pixelsOf) may keep an earlier file's pixels.
        const std::string out = "out" + std::to_string(bytes) + ".exr";
        f.scene(sceneHeader() + "  - {id: plate, type: Read, file: " + name + ", colorspace: raw}\n" +
                "  - {id: out, type: Write, in: plate, file: " + out + "}\n");
        const CliResult r = f.run("render scene.yaml --quiet --tile-size 16", 60);
        EXPECT_TRUE(succeeded(r));
        EXPECT_EQ(pixelsOf(f.path(out).string()), expected);
    }
}

// --- Aperture images ------------------------------------------------------------------------

TEST(RobustImageFiles, ApertureImageFifoIsRefusedWithoutBlocking) {
    RobustFolder f;
    ASSERT_EQ(::mkfifo(f.path("iris.png").c_str(), 0644), 0);
    expectRefusedIn(f, apertureScene("iris.png"), {"node 'blur'", "cannot read aperture image 'iris.png'", "FIFO"});
}

TEST(RobustImageFiles, TruncatedApertureImageIsOneLine) {
    const std::string png = noiseImage("png", OIIO::TypeDesc::UINT8);
    expectRefused("iris.png", png.substr(0, png.size() / 2), apertureScene("iris.png"),
                  {"node 'blur'", "cannot read aperture image", "PNG read error"});
}

TEST(RobustImageFiles, OversizedApertureImageIsOneLine) {
    expectRefused("iris.png", pngClaiming(noiseImage("png", OIIO::TypeDesc::UINT8), 60000, 60000),
                  apertureScene("iris.png"), {"node 'blur'", "60000 x 60000 pixels"});
}

TEST(RobustImageFiles, DeviceAsApertureImage) {
    RobustFolder f;
    expectRefusedIn(f, apertureScene("/dev/urandom"),
                    {"node 'blur'", "cannot read aperture image '/dev/urandom'", "character device"});
}

TEST(RobustImageFiles, TiledApertureImageRenders) {
    RobustFolder f;
    OIIO::ImageSpec spec(48, 48, 1, OIIO::TypeDesc::HALF);
    spec.tile_width = spec.tile_height = 16;
    OIIO::ImageBuf disc(spec);
    const float white[] = {1.f};
    OIIO::ImageBufAlgo::render_box(disc, 8, 8, 39, 39, white, true);
    ASSERT_TRUE(disc.write(f.path("iris.exr").string())) << disc.geterror();
    f.scene(apertureScene("iris.exr"));
    const CliResult r = f.run("render scene.yaml --quiet", 60);
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

}  // namespace
