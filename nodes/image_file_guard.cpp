#include "nodes/image_file_guard.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <set>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace filmcomp::nodes {
namespace {

constexpr int kSgiHeaderBytes = 512;
constexpr unsigned kSgiRle = 1;

// A descriptor closed on every way out.
class ReadOnlyFile {
public:
    explicit ReadOnlyFile(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)) {}
    ~ReadOnlyFile() {
        if (fd_ >= 0) ::close(fd_);
    }
    ReadOnlyFile(const ReadOnlyFile&) = delete;
    ReadOnlyFile& operator=(const ReadOnlyFile&) = delete;

    bool isOpen() const { return fd_ >= 0; }
    long long size() const {
        struct stat st {};
        return ::fstat(fd_, &st) == 0 ? (long long)st.st_size : -1;
    }
    // Exactly `n` bytes at `offset`, or false.
    bool read(long long offset, size_t n, unsigned char* into) const {
        size_t done = 0;
        while (done < n) {
            const ssize_t got = ::pread(fd_, into + done, n - done, off_t(offset + (long long)done));
            if (got <= 0) return false;
            done += size_t(got);
        }
        return true;
    }

private:
    int fd_;
};

unsigned bigEndian16(const unsigned char* p) { return unsigned(p[0]) << 8 | p[1]; }
uint32_t bigEndian32(const unsigned char* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}
unsigned littleEndian16(const unsigned char* p) { return unsigned(p[1]) << 8 | p[0]; }
uint32_t littleEndian32(const unsigned char* p) {
    return uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0];
}

// Whether one RLE row decodes to exactly `width` values without reading past its bytes, as OIIO
// 2.4's uncompress_rle_channel walks it: a count byte (or 16-bit word) whose low 7 bits are the
// run's length; with bit 7 the run's values follow, without it one value repeats; count 0 ends.
bool rleRowFits(const std::vector<unsigned char>& row, unsigned bytesPerValue, long long width) {
    const size_t n = row.size();
    size_t i = 0;
    long long left = width;
    while (i < n) {
        if (i + bytesPerValue > n) return false;
        const unsigned word = bytesPerValue == 1 ? row[i] : bigEndian16(&row[i]);
        i += bytesPerValue;
        const unsigned count = word & 0x7F;
        if (count == 0) break;
        if (count > left) return false;
        left -= count;
        const size_t bytes = (word & 0x80) ? size_t(count) * bytesPerValue : bytesPerValue;
        if (bytes > n - i) return false;
        i += bytes;
    }
    // OIIO calls anything else corrupt, but still hands the row on (zeros) without saying so.
    return i == n && left == 0;
}

// Why OIIO 2.4 must not read this SGI file, "" when it may: the header, the RLE offset tables
// against the file's size and every RLE row's runs against the row's width, as OIIO 2.4 decodes
// them (it reads past an offset table smaller than the image, writes past a row whose runs are
// longer than it, reads past a 16-bit row of an odd byte count).
std::string whySgiIsUnsafe(const ReadOnlyFile& file, long long size) {
    unsigned char header[kSgiHeaderBytes] = {};
    if (size < kSgiHeaderBytes || !file.read(0, kSgiHeaderBytes, header)) return "SGI header cut short";
    const unsigned storage = header[2], bytesPerValue = header[3], dimension = bigEndian16(header + 4);
    const long long xsize = bigEndian16(header + 6), ysize = bigEndian16(header + 8), zsize = bigEndian16(header + 10);
    if (bytesPerValue != 1 && bytesPerValue != 2)
        return "SGI bytes per channel is " + std::to_string(bytesPerValue) + ", not 1 or 2";
    if (dimension < 1 || dimension > 3) return "SGI dimension is " + std::to_string(dimension) + ", not 1, 2 or 3";
    const long long height = dimension == 1 ? 1 : ysize;
    const long long channels = dimension == 3 ? zsize : 1;
    if (xsize == 0 || height == 0 || channels == 0)
        return "the SGI header describes an empty image (" + std::to_string(xsize) + " x " + std::to_string(height) +
               " x " + std::to_string(channels) + ")";
    if (storage != kSgiRle) return "";

    // Row y of channel c is entry y + c * height of both tables (start offsets, then lengths),
    // which OIIO sizes by the header's ysize * zsize whatever the dimension says.
    const long long entries = ysize * zsize;
    if (entries < height * channels) return "the SGI RLE offset table is smaller than the image";
    if (size < kSgiHeaderBytes + 8 * entries) return "the SGI RLE offset table is cut short";
    std::vector<unsigned char> tables(size_t(8 * entries));
    if (!file.read(kSgiHeaderBytes, tables.size(), tables.data())) return "the SGI RLE offset table is cut short";
    // Writers may share identical rows; each is checked once. Rows that are not shared do not
    // overlap, so together they are at most the file: more means rows laid over one another,
    // whose checking alone would read the file many times over.
    std::set<std::pair<long long, long long>> checked;
    long long scanned = 0;
    std::vector<unsigned char> row;
    for (long long c = 0; c < channels; ++c)
        for (long long y = 0; y < height; ++y) {
            const long long entry = y + c * height;
            const long long start = bigEndian32(&tables[size_t(4 * entry)]);
            const long long length = bigEndian32(&tables[size_t(4 * (entries + entry))]);
            const std::string where = "row " + std::to_string(y) + " of channel " + std::to_string(c);
            if (start + length > size) return "the SGI RLE data of " + where + " lies beyond the end of the file";
            if (!checked.insert({start, length}).second) continue;
            scanned += length;
            if (scanned > size) return "the SGI RLE rows overlap one another";
            row.resize(size_t(length));
            if (!file.read(start, row.size(), row.data()) || !rleRowFits(row, bytesPerValue, xsize))
                return "corrupt SGI RLE data in " + where;
        }
    return "";
}


// How many values a DPX element's pixel has, as OIIO 2.4's libdpx counts them: one unless the
// descriptor says RGB(A), a 4:2:2 or 4:4:4 video layout or a user-defined 2 to 8 components.
int dpxComponents(unsigned descriptor) {
    switch (descriptor) {
        case 50: case 102: return 3;           // RGB, CbYCr
        case 51: case 52: case 103: return 4;  // RGBA, ABGR, CbYCrA
        case 100: return 2;                    // CbYCrY
        case 101: return 3;                    // CbYACrYA
        default: break;
    }
    return descriptor >= 150 && descriptor <= 156 ? int(descriptor) - 148 : 1;
}

// Why OIIO 2.4 must not read this DPX file, "" when it may (bounds its later releases check):
// a user-data size beyond the file (2.4 allocates it, several times over, before anything
// else); a frame whose decode buffer (pixels x up to 4 values x their bytes, RGB conversion
// included) or row offsets overflow the 32-bit ints 2.4 computes them in, which then sizes the
// buffer far too small for the rows it reads; a bit depth DPX does not have; and one-channel
// 10-bit "filled" rows whose width is not a multiple of 3 (2.4 swaps past the end of the row).
std::string whyDpxIsUnsafe(const ReadOnlyFile& file, long long size) {
    constexpr size_t kHeaderBytes = 780 + 8 * 72;  // file and image headers, 8 image elements
    unsigned char header[kHeaderBytes] = {};
    if (size < long(kHeaderBytes) || !file.read(0, kHeaderBytes, header)) return "DPX header cut short";
    const bool big = std::memcmp(header, "SDPX", 4) == 0;
    auto u16 = [&](size_t at) { return big ? bigEndian16(header + at) : littleEndian16(header + at); };
    auto u32 = [&](size_t at) { return big ? bigEndian32(header + at) : littleEndian32(header + at); };
    constexpr uint32_t kUndefined = 0xFFFFFFFFu;
    const uint32_t userBytes = u32(32);
    if (userBytes != 0 && userBytes != kUndefined && userBytes > size)
        return "the DPX header claims " + std::to_string(userBytes) + " bytes of user data in a file of " +
               std::to_string(size);
    const long long width = u32(772), height = u32(776);
    constexpr long long kIntLimit = 1LL << 31;
    // OIIO 2.4 counts the elements itself when the header's count is not 1 to 8: every slot
    // whose descriptor is defined (not 255) is checked.
    for (unsigned e = 0; e < 8; ++e) {
        const size_t at = 780 + 72 * size_t(e);
        const unsigned descriptor = header[at + 20], bits = header[at + 23], packing = u16(at + 24);
        if (descriptor == 255) continue;
        const std::string element = "DPX image element " + std::to_string(e);
        if (bits != 1 && bits != 8 && bits != 10 && bits != 12 && bits != 16 && bits != 32 && bits != 64)
            return element + " has " + std::to_string(bits) + "-bit samples";
        const long long bytes = bits == 1 ? 8 : bits <= 8 ? 1 : bits <= 16 ? 2 : bits / 8;
        const long long pixelBytes = std::max(dpxComponents(descriptor), 4) * bytes;  // at most 64
        const uint32_t rowPadding = u32(at + 32);
        const long long padding = rowPadding == kUndefined ? 0 : rowPadding;
        // Width and height are at most 2^32 - 1 each: divided, never multiplied past 2^63.
        const long long rowBytes = width * pixelBytes + padding;
        if (width > kIntLimit / pixelBytes || (height > 0 && rowBytes > (kIntLimit - 1) / height))
            return element + " (" + std::to_string(width) + " x " + std::to_string(height) + " pixels of " +
                   std::to_string(bits) + "-bit samples) is beyond the 2 GB OIIO 2.4 can address in a DPX frame";
        if (dpxComponents(descriptor) == 1 && bits == 10 && (packing == 1 || packing == 2) && width % 3 != 0)
            return element + " is one-channel 10-bit filled, " + std::to_string(width) +
                   " pixels wide: OIIO 2.4 reads such rows only when the width is a multiple of 3";
    }
    return "";
}

}  // namespace

ReaderChoice chooseReader(const std::string& path) {
    const ReadOnlyFile file(path);
    const long long size = file.isOpen() ? file.size() : -1;
    if (size < 0) return {"", "", errno};
    unsigned char magic[8] = {};
    const size_t got = size_t(std::min<long long>(size, 8));
    if (got > 0 && !file.read(0, got, magic)) return {"", "", errno ? errno : EIO};
    auto starts = [&](const char* bytes, size_t n) { return got >= n && std::memcmp(magic, bytes, n) == 0; };
    ReaderChoice choice;
    if (starts("\x76\x2f\x31\x01", 4)) choice.format = "openexr";
    else if (starts("II*\0", 4) || starts("MM\0*", 4) || starts("II+\0", 4) || starts("MM\0+", 4)) choice.format = "tiff";
    else if (starts("\x89PNG\r\n\x1a\n", 8)) choice.format = "png";
    else if (starts("\xff\xd8\xff", 3)) choice.format = "jpeg";
    else if (starts("SDPX", 4) || starts("XPDS", 4)) choice.format = "dpx";
    else if (starts("#?", 2)) choice.format = "hdr";
    else if (starts("\x01\xda", 2)) choice.format = "sgi";
    else
        return {"", size == 0 ? "the file is empty"
                              : "not a file format filmcomp reads (EXR, TIFF, PNG, JPEG, DPX, Radiance HDR, SGI; "
                                "others can be converted with oiiotool)"};
    if (choice.format == "sgi") choice.refusal = whySgiIsUnsafe(file, size);
    if (choice.format == "dpx") choice.refusal = whyDpxIsUnsafe(file, size);
    if (!choice.refusal.empty()) choice.format.clear();
    return choice;
}

}  // namespace filmcomp::nodes
