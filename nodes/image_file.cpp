#include "nodes/image_file.h"

#include "nodes/image_file_guard.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <sstream>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define FILMCOMP_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FILMCOMP_ASAN 1
#endif
#endif
#if defined(FILMCOMP_ASAN) || defined(__SANITIZE_THREAD__)
#define FILMCOMP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FILMCOMP_SANITIZED 1
#endif
#endif
#ifdef FILMCOMP_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif
#ifdef FILMCOMP_ASAN
#include <sanitizer/lsan_interface.h>
#endif

namespace filmcomp::nodes {
namespace {

// A tile larger than this is a hostile header, not an image: OIIO would allocate a whole tile
// to read the image's edge.
constexpr long long kMaxTilePixels = 1LL << 24;
constexpr long long kMaxCoordinate = 1LL << 30;

std::string systemError(int error) {
    if (error == EMFILE) {
        rlimit limit{};
        const std::string n = ::getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
                                  ? std::to_string(limit.rlim_cur)
                                  : "unknown";
        return "too many open files (the limit is " + n + ", see ulimit -n)";
    }
    std::string text = std::strerror(error);
    if (!text.empty()) text[0] = char(std::tolower(static_cast<unsigned char>(text[0])));
    return text;
}

std::string kindOf(mode_t mode) {
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "a special file";
}

// Why `path` is not a file to open as an image, "" when it is. stat() comes before any open()
// because open() of a FIFO blocks until a writer comes, and a device never ends. The real cause
// of a failing open (no descriptor left, no permission), which OIIO would report as "not an
// OpenEXR file", is chooseReader's errno.
std::string whyUnreadable(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int error = errno;
        struct stat link {};
        if (error == ENOENT && ::lstat(path.c_str(), &link) == 0) return "a symbolic link to a missing file";
        return error == ENOENT ? "no such file" : systemError(error);
    }
    if (S_ISDIR(st.st_mode)) return "it is a directory, not an image file";
    if (!S_ISREG(st.st_mode)) return "it is " + kindOf(st.st_mode) + ", not a regular file";
    // Whether it opens is chooseReader's first step, which reports errno (permissions, descriptors).
    return "";
}

// OIIO as packaged by Debian prints its debug messages on stderr (e.g. "OIIO DEBUG: ImageBuf
// unable to allocate ...", whose text is also in the error OIIO returns). Off unless the user
// asks for them with OPENIMAGEIO_DEBUG.
void silenceOiioDebug() {
    static const bool silenced = [] {
        if (!std::getenv("OPENIMAGEIO_DEBUG")) OIIO::attribute("debug", 0);
        return true;
    }();
    (void)silenced;
}

// OIIO 2.4's PNG reader records libpng's errors but then returns to libpng (instead of jumping
// out), so libpng's default handler also prints them: "libpng error: IDAT: Read error: hit end
// of file" on stderr, unasked, before the error OIIO returns. No API turns that off, so while
// OIIO runs, stderr (descriptor 2, process-wide) goes to a temporary file; lines from libpng are
// then folded into the error, anything else (another thread's output) is passed on. One capture
// at a time, hence the lock, so ImageFile captures only what may chatter (see quiet_).
//
// The same jump out of OIIO leaks OIIO's error message (a std::string temporary alive in
// PngReadCallback) for every PNG cut short: under LeakSanitizer, allocations made meanwhile are
// not reported, since that leak is the library's and would fail every such read.
class StderrCapture {
public:
    StderrCapture() : lock_(mutex()) {
        std::fflush(stderr);
        keepSanitizerReportsOnStderr();
        FILE* sink = sinkFile();
        if (!sink) return;
        saved_ = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);
        // Without a descriptor to spare OIIO still runs, only uncaptured.
        if (saved_ < 0) return;
        if (::ftruncate(::fileno(sink), 0) != 0 || ::lseek(::fileno(sink), 0, SEEK_SET) != 0 ||
            ::dup2(::fileno(sink), STDERR_FILENO) < 0) {
            ::close(saved_);
            saved_ = -1;
        }
    }
    ~StderrCapture() { finish(); }
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    // Restores stderr and returns what libpng printed, one message a line without its prefix.
    std::vector<std::string> finish() {
        std::vector<std::string> library;
        if (saved_ < 0) return library;
        std::fflush(stderr);
        ::dup2(saved_, STDERR_FILENO);
        ::close(saved_);
        saved_ = -1;
        char buffer[16384];
        const ssize_t n = ::pread(::fileno(sinkFile()), buffer, sizeof buffer, 0);
        std::istringstream lines(std::string(buffer, size_t(std::max<ssize_t>(n, 0))));
        std::string passOn;
        for (std::string line; std::getline(lines, line);) {
            const size_t text = line.find(": ");
            if (line.rfind("libpng ", 0) == 0 && text != std::string::npos) library.push_back(line.substr(text + 2));
            else passOn += line + "\n";
        }
        if (!passOn.empty() && ::write(STDERR_FILENO, passOn.data(), passOn.size()) < 0) {
            // Nowhere left to say it.
        }
        return library;
    }

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    // Kept open once made (under the lock): a capture must still work when descriptors run short.
    static FILE* sinkFile() {
        static FILE* sink = nullptr;
        if (!sink) sink = std::tmpfile();
        return sink;
    }
    // A sanitizer report (a bug caught while stderr is captured) must still reach the terminal.
    static void keepSanitizerReportsOnStderr() {
#ifdef FILMCOMP_SANITIZED
        static const bool kept = [] {
            const int fd = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);
            if (fd >= 0) __sanitizer_set_report_fd(reinterpret_cast<void*>(static_cast<intptr_t>(fd)));
            return true;
        }();
        (void)kept;
#endif
    }

    std::lock_guard<std::mutex> lock_;
#ifdef FILMCOMP_ASAN
    __lsan::ScopedDisabler libraryLeaks_;
#endif
    int saved_ = -1;
};

// One line from OIIO's error text (often several lines repeating one another, e.g. "Read error:
// hit end of file" then "PNG read error: IDAT: Read error: hit end of file") and what the
// library printed: each message once, a message contained in another dropped.
std::string oneLine(const std::string& error, const std::vector<std::string>& printed) {
    std::vector<std::string> messages;
    auto add = [&](std::string m) {
        m.erase(0, m.find_first_not_of(" \t\r"));
        m.erase(m.find_last_not_of(" \t\r") + 1);
        if (m.empty()) return;
        for (const std::string& had : messages)
            if (had.find(m) != std::string::npos) return;
        messages.erase(std::remove_if(messages.begin(), messages.end(),
                                      [&](const std::string& had) { return m.find(had) != std::string::npos; }),
                       messages.end());
        messages.push_back(std::move(m));
    };
    std::istringstream lines(error);
    for (std::string line; std::getline(lines, line);) add(line);
    for (const std::string& m : printed) add(m);
    std::string text;
    for (const std::string& m : messages) text += (text.empty() ? "" : "; ") + m;
    return text.empty() ? "unknown error" : text;
}

}  // namespace

ImageFile::ImageFile(std::string path, std::string what, SourceLocation where)
    : path_(std::move(path)), what_(std::move(what)), where_(std::move(where)) {
    silenceOiioDebug();
    // Colour exactly as stored: OIIO would otherwise premultiply unassociated alpha (PNG) on
    // display-encoded values, before the transfer curve is decoded.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    // The format is not known before the file is open: every open is captured (it reads a header
    // only, so the lock is held briefly). The file is checked with the capture's descriptors
    // taken, so that chooseReader's open meets the limit OIIO will.
    StderrCapture capture;
    if (const std::string why = whyUnreadable(path_); !why.empty()) fail(why);
    const ReaderChoice reader = chooseReader(path_);
    if (reader.error != 0) fail(systemError(reader.error));
    if (!reader.refusal.empty()) fail(reader.refusal);
    // Created by the format's name, OIIO uses that reader only (never tries the others).
    in_ = OIIO::ImageInput::create(reader.format, false, &config);
    if (!in_) fail(oneLine(OIIO::geterror(), capture.finish()));
    errno = 0;
    OIIO::ImageSpec opened;
    const bool ok = in_->open(path_, opened, config);
    // OIIO reports a file it could not open for want of descriptors as not in its format.
    const int openError = errno;
    const std::vector<std::string> printed = capture.finish();
    if (!ok) {
        const std::string error = in_->geterror();
        if (openError == EMFILE || openError == ENFILE) fail(systemError(openError));
        fail(oneLine(error, printed));
    }
    // A copy: asking for another part's spec moves the ImageInput to that part.
    const OIIO::ImageSpec first = in_->spec();
    if (first.deep) fail("deep images are not supported");
    if (first.depth > 1) fail("volume images are not supported");
    if (first.nchannels < 1) fail("the image has no channels");
    // Band-lazy formats report errors through OIIO only; the others are decoded whole, once, so
    // holding the capture's lock meanwhile costs little.
    quiet_ = !rowsReadInAnyOrder();
    parts_.push_back({0, first, 0});
    channels_ = first.channelnames;
    for (int c = 0; c < first.nchannels; ++c) channelTypes_.push_back(first.channelformat(c));
    for (int s = 1;; ++s) {
        OIIO::ImageSpec part = in_->spec(s, 0);
        if (part.format == OIIO::TypeDesc::UNKNOWN) break;
        const std::string name = part.get_string_attribute("oiio:subimagename");
        const std::string label = "part " + std::to_string(s) + (name.empty() ? "" : " '" + name + "'");
        if (part.deep || part.depth > 1) {
            skipped_.push_back(label + " left out: deep and volume parts are not supported");
            continue;
        }
        if (part.x != first.x || part.y != first.y || part.width != first.width || part.height != first.height) {
            skipped_.push_back(label + " left out: its data window differs from part 0's");
            continue;
        }
        std::vector<std::string> names = part.channelnames;
        auto taken = [&](const std::string& n) {
            return std::find(channels_.begin(), channels_.end(), n) != channels_.end() ||
                   std::find(names.begin(), names.end(), n) != names.end();
        };
        bool clash = false;
        for (std::string& c : names) {
            if (std::find(channels_.begin(), channels_.end(), c) == channels_.end()) continue;
            clash = name.empty() || taken(name + "." + c);
            if (clash) break;
            c = name + "." + c;
        }
        if (clash) {
            skipped_.push_back(label + " left out: its channel names are already taken");
            continue;
        }
        parts_.push_back({s, part, int(channels_.size())});
        channels_.insert(channels_.end(), names.begin(), names.end());
        for (int c = 0; c < part.nchannels; ++c) channelTypes_.push_back(part.channelformat(c));
    }
    // Asking for a part past the last one is how the parts are counted, not an error.
    (void)in_->geterror();
    for (const Part& part : parts_) {
        const OIIO::ImageSpec& s = part.spec;
        // A header's origin and size are ints each, but their sum (the far edge) and the tile and
        // reach arithmetic on the window need headroom: windows stay within +-2^30 pixels.
        auto fits = [](long long origin, long long size) {
            return size >= 0 && origin >= -kMaxCoordinate && origin + size <= kMaxCoordinate;
        };
        if (!fits(s.x, s.width) || !fits(s.y, s.height) || !fits(s.full_x, s.full_width) ||
            !fits(s.full_y, s.full_height))
            fail("its window (" + std::to_string(s.width) + " x " + std::to_string(s.height) + " at " +
                 std::to_string(s.x) + ", " + std::to_string(s.y) + "; display " + std::to_string(s.full_width) +
                 " x " + std::to_string(s.full_height) + " at " + std::to_string(s.full_x) + ", " +
                 std::to_string(s.full_y) + ") reaches beyond +-2^30 pixels");
        if (s.tile_width > 0 && (s.tile_height <= 0 || s.tile_depth != 1 ||
                                 (long long)s.tile_width * s.tile_height > kMaxTilePixels))
            fail("invalid tiles of " + std::to_string(s.tile_width) + " x " + std::to_string(s.tile_height) + " x " +
                 std::to_string(s.tile_depth) + " pixels");
    }
}

ImageFile::~ImageFile() = default;

bool ImageFile::rowsReadInAnyOrder() const {
    const std::string format = in_->format_name();
    return format == "openexr" || format == "tiff";
}

void ImageFile::fail(const std::string& why) const {
    throw Error("cannot read " + what_ + "'" + path_ + "': " + why, where_);
}

void ImageFile::readRows(int y0, int y1, float* pixels) const {
    for (const Part& part : parts_) readPart(part, y0, y1, pixels);
}

// The part's channels go to their place in each pixel of channels(): OIIO writes with strides.
void ImageFile::readPart(const Part& part, int y0, int y1, float* pixels) const {
    const OIIO::ImageSpec& s = part.spec;
    const int n = s.nchannels;
    const OIIO::stride_t pixelBytes = OIIO::stride_t(channels_.size() * sizeof(float));
    const OIIO::stride_t rowBytes = pixelBytes * s.width;
    float* first = pixels + part.firstChannel;
    std::optional<StderrCapture> capture;
    if (quiet_) capture.emplace();
    bool ok = true;
    if (s.tile_width <= 0) {
        // OIIO 2.4's read_scanlines divides by the TIFF rows per strip, which tiled files do not
        // have (a SIGFPE): tiled files go through read_tiles below.
        ok = in_->read_scanlines(part.subimage, 0, y0, y1, s.z, 0, n, OIIO::TypeDesc::FLOAT, first, pixelBytes,
                                 rowBytes);
    } else {
        // read_tiles takes whole tile rows (the last may end at the image's edge): the rows
        // covering [y0, y1), read aside when they reach beyond it.
        const int t0 = s.y + (y0 - s.y) / s.tile_height * s.tile_height;
        const int t1 = std::min(s.y + s.height, s.y + (y1 - s.y + s.tile_height - 1) / s.tile_height * s.tile_height);
        if (t0 == y0 && t1 == y1) {
            ok = in_->read_tiles(part.subimage, 0, s.x, s.x + s.width, y0, y1, s.z, s.z + 1, 0, n,
                                 OIIO::TypeDesc::FLOAT, first, pixelBytes, rowBytes);
        } else {
            std::vector<float> rows(size_t(t1 - t0) * size_t(s.width) * size_t(n));
            ok = in_->read_tiles(part.subimage, 0, s.x, s.x + s.width, t0, t1, s.z, s.z + 1, 0, n,
                                 OIIO::TypeDesc::FLOAT, rows.data());
            for (int y = y0; ok && y < y1; ++y)
                for (int x = 0; x < s.width; ++x)
                    std::copy_n(&rows[(size_t(y - t0) * size_t(s.width) + size_t(x)) * size_t(n)], n,
                                first + (size_t(y - y0) * size_t(s.width) + size_t(x)) * channels_.size());
        }
    }
    const std::vector<std::string> printed = capture ? capture->finish() : std::vector<std::string>{};
    if (!ok) fail(oneLine(in_->geterror(), printed));
}

}  // namespace filmcomp::nodes
