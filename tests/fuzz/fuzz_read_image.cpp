// libFuzzer target for image files through Read and Defocus's aperture image (scripts/fuzz.sh
// builds and runs it).
//
// Byte 0 of an input picks the file's extension (a user's name for it: the reader is chosen by
// the content, nodes/image_file_guard.cpp) and, with its top bit, whether the image is a Read or
// an aperture image; the other bytes are the file. Formats Read refuses stay in the list: their
// seeds mutate into the formats it reads. The contract under test: describing and
// rendering the image either works or throws filmcomp::Error, whatever the bytes; nothing else
// may escape, and nothing may crash, leak, overflow or hit undefined behaviour (the target is
// built with ASan + UBSan). Images whose header claims more than a small size are refused by the
// engine's pixel limit, so the fuzzer spends its time in the parsers, not in legitimate work.
#include <filmcomp/engine.h>
#include <filmcomp/graph.h>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace filmcomp;

namespace {

// scripts/fuzz.sh makes its seeds with these indices: keep the two lists in step.
const char* const kExtensions[] = {"exr", "png", "tif", "jpg", "gif", "bmp", "tga", "hdr", "ppm", "dpx", "sgi", "webp"};
constexpr unsigned kApertureBit = 0x80;

fs::path gFolder;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    gFolder = fs::temp_directory_path() / ("filmcomp-fuzz-read-" + std::to_string(::getpid()));
    fs::remove_all(gFolder);
    fs::create_directories(gFolder);
    std::atexit([] {
        std::error_code ec;
        fs::remove_all(gFolder, ec);
    });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const unsigned pick = data[0];
    const std::string extension = kExtensions[(pick & ~kApertureBit) % (sizeof kExtensions / sizeof *kExtensions)];
    const std::string file = (gFolder / ("image." + extension)).string();
    std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data + 1),
                                                                  std::streamsize(size - 1));
    RenderOptions options;
    options.threads = 1;
    options.tileSize = 16;
    options.cache = std::make_shared<Cache>(size_t(16) << 20);
    options.maxImagePixels = 256 * 256;
    try {
        GraphBuilder g;
        if (pick & kApertureBit) {
            g.add("plate", "Constant", {{"size", Value(Value::List{24, 16})}});
            g.add("image", "Defocus", {{"in", "plate"}, {"size", 5}, {"aperture", Value::map({{"image", file}})}});
        } else {
            g.add("image", "Read", {{"file", file}});
        }
        Engine engine(g.build(), options);
        const ImageInfo info = engine.info("image");
        // Many channels of a small window are still much memory.
        if (info.dataWindow.area() * (long long)info.channels.size() > 1 << 20) return 0;
        engine.render("image");
    } catch (const Error&) {
        // The one way a bad image may fail.
    }
    return 0;
}
