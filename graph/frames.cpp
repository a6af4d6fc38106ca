#include <filmcomp/frames.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace filmcomp {

namespace {

// --- Frame lists ---------------------------------------------------------------------------------

std::string trimmed(const std::string& s) {
    const size_t first = s.find_first_not_of(" \t");
    if (first == std::string::npos) return "";
    return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

Error listError(const std::string& list, const std::string& why) {
    return Error("frame list '" + list + "': " + why);
}

// One item of a frame list: N, A-B or A-BxS.
struct FrameRange {
    int first = 0, last = 0, step = 1;
    int64_t count() const { return (int64_t(last) - first) / step + 1; }
};

FrameRange parseRange(const std::string& item, const std::string& list) {
    const char* p = item.data();
    const char* end = item.data() + item.size();
    // from_chars reads the sign too, so "-5--1" is -5, then '-', then -1.
    auto readInt = [&](int& out) {
        auto [next, ec] = std::from_chars(p, end, out);
        if (ec == std::errc::result_out_of_range)
            throw listError(list, "the item '" + item + "' has a number too large for a frame");
        p = next;
        return ec == std::errc();
    };
    FrameRange r;
    bool wellFormed = readInt(r.first);
    r.last = r.first;
    if (wellFormed && p != end) wellFormed = *p++ == '-' && readInt(r.last);
    if (wellFormed && p != end) wellFormed = *p++ == 'x' && readInt(r.step);
    if (!wellFormed || p != end)
        throw listError(list, "the item '" + item + "' is not a frame N or a range A-B or A-BxS of whole numbers");
    if (r.last < r.first) throw listError(list, "the range '" + item + "' ends before it starts");
    if (r.step < 1) throw listError(list, "the range '" + item + "' has a step below 1");
    return r;
}

// --- Frame patterns ------------------------------------------------------------------------------

// A printf width beyond any file name's length (NAME_MAX) is a typo, not a padding (and
// "%01000000000d" must not allocate a gigabyte).
constexpr int kMaxPadding = 255;

// A frame pattern found in a path: `length` characters at `position`, replaced by the frame
// zero-padded to `padding` characters (0 or 1: unpadded).
struct FramePattern {
    size_t position = 0, length = 0;
    int padding = 0;
};

bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

bool isNameCharacter(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The pattern starting at path[i], if one does: a run of '#' or '@', "%d", "%0Nd", "$F", "$FN".
std::optional<FramePattern> patternAt(const std::string& path, size_t i) {
    const char c = path[i];
    if (c == '#' || c == '@') {
        const size_t run = std::min(path.find_first_not_of(c, i), path.size()) - i;
        return FramePattern{i, run, int(run)};
    }
    if (c == '%') {
        size_t j = i + 1;
        if (j < path.size() && path[j] == '0') {
            ++j;
            int padding = 0;
            for (; j < path.size() && isDigit(path[j]) && padding <= kMaxPadding; ++j)
                padding = padding * 10 + (path[j] - '0');
            if (padding <= kMaxPadding && j < path.size() && path[j] == 'd')
                return FramePattern{i, j + 1 - i, padding};
        } else if (j < path.size() && path[j] == 'd') {
            return FramePattern{i, 2, 0};
        }
        return std::nullopt;
    }
    if (c == '$' && path.compare(i + 1, 1, "F") == 0) {
        size_t j = i + 2;
        int padding = 0;
        if (j < path.size() && path[j] >= '1' && path[j] <= '9') padding = path[j++] - '0';
        // $FF, $FPS, $F12 are other Houdini variables, not the frame.
        if (j < path.size() && isNameCharacter(path[j])) return std::nullopt;
        return FramePattern{i, j - i, padding};
    }
    return std::nullopt;
}

// Only in the file's name: folders such as "user@host" or "take#2" are not sequences.
std::vector<FramePattern> framePatterns(const std::string& path) {
    std::vector<FramePattern> found;
    const size_t slash = path.rfind('/');
    for (size_t i = slash == std::string::npos ? 0 : slash + 1; i < path.size();) {
        std::optional<FramePattern> pattern = patternAt(path, i);
        if (!pattern) { ++i; continue; }
        found.push_back(*pattern);
        i += pattern->length;
    }
    return found;
}

// As printf's "%0*d": the sign counts in the padding, so -5 with 4 is "-005".
std::string padded(int frame, int padding) {
    const std::string sign = frame < 0 ? "-" : "";
    const std::string digits = std::to_string(std::abs(int64_t(frame)));
    const int64_t zeros = int64_t(padding) - int64_t(sign.size() + digits.size());
    return sign + std::string(size_t(std::max<int64_t>(zeros, 0)), '0') + digits;
}

// The frame whose file `name` is under the file name pattern `namePattern`, if any. The digits
// where the first pattern starts are read in every length they could have (a digit may follow
// the pattern), and kept only if printing that frame gives back `name`, so padding must match.
std::optional<int> frameOfName(const std::string& name, const std::string& namePattern,
                               const FramePattern& first) {
    const size_t at = first.position;
    if (name.size() <= at || name.compare(0, at, namePattern, 0, at) != 0) return std::nullopt;
    const char* digits = name.data() + at;
    for (size_t end = at + (name[at] == '-'); end < name.size() && isDigit(name[end]); ++end) {
        int frame = 0;
        if (std::from_chars(digits, name.data() + end + 1, frame).ec != std::errc()) break;  // too long for an int
        if (frameFile(namePattern, frame) == name) return frame;
    }
    return std::nullopt;
}

}  // namespace

std::vector<int> parseFrames(const std::string& list) {
    if (trimmed(list).empty()) throw listError(list, "the list is empty");
    std::vector<FrameRange> ranges;
    int64_t total = 0;
    size_t start = 0;
    while (true) {
        const size_t comma = list.find(',', start);
        const std::string item = trimmed(list.substr(start, comma - start));
        if (item.empty()) throw listError(list, "an item is empty");
        ranges.push_back(parseRange(item, list));
        // Counted before anything is expanded: "1-2000000000" must not allocate.
        total += ranges.back().count();
        if (total > int64_t(kMaxFrames)) throw listError(list, "more than " + std::to_string(kMaxFrames) + " frames");
        if (comma == std::string::npos) break;
        start = comma + 1;
    }

    std::vector<int> frames;
    frames.reserve(size_t(total));
    for (const FrameRange& r : ranges)
        for (int64_t i = 0; i < r.count(); ++i) frames.push_back(int(r.first + i * r.step));

    std::vector<int> sorted = frames;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end())
        throw listError(list, "frame " + std::to_string(*twice) + " is listed twice");
    return frames;
}

MissingFrames parseMissingFrames(const std::string& text) {
    if (text == "error") return MissingFrames::Error;
    if (text == "black") return MissingFrames::Black;
    if (text == "hold") return MissingFrames::Hold;
    throw Error("expected error, black or hold, got '" + text + "'");
}

bool hasFramePattern(const std::string& path) { return !framePatterns(path).empty(); }

std::string frameFile(const std::string& path, int frame) {
    std::string out;
    size_t copied = 0;
    for (const FramePattern& p : framePatterns(path)) {
        out.append(path, copied, p.position - copied);
        out += padded(frame, p.padding);
        copied = p.position + p.length;
    }
    return out.append(path, copied, std::string::npos);
}

std::vector<int> framesOnDisk(const std::string& pattern) {
    namespace fs = std::filesystem;
    const fs::path path(pattern);
    const std::string namePattern = path.filename().string();
    const std::vector<FramePattern> patterns = framePatterns(namePattern);
    if (patterns.empty()) return {};
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");

    std::vector<int> frames;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
        if (std::optional<int> frame = frameOfName(it->path().filename().string(), namePattern, patterns.front()))
            frames.push_back(*frame);
    std::sort(frames.begin(), frames.end());
    return frames;
}

}  // namespace filmcomp
