#include <filmcomp/output_file.h>

#include <filmcomp/engine.h>
#include <filmcomp/error.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <system_error>
#include <utility>

namespace filmcomp {
namespace {

namespace fs = std::filesystem;

// Every temporary's name starts with this, so leftovers are recognisable and nothing else is
// ever taken for one.
constexpr char kPrefix[] = ".filmcomp-tmp-";
constexpr size_t kHostDigits = 12;
constexpr size_t kRandomDigits = 8;
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

std::string systemMessage(int error) { return std::generic_category().message(error); }

std::string cannotWrite(const std::string& target, const std::string& why) {
    return "cannot write '" + target + "': " + why;
}

std::string hex(uint64_t value, size_t digits) {
    std::string text(digits, '0');
    for (size_t i = digits; i-- > 0; value >>= 4) text[i] = "0123456789abcdef"[value & 15];
    return text;
}

// The host name, hashed (FNV-1a): farm machines share folders over NFS, and a process id only
// means something on the host that made it. 48 bits keep a collision between two hosts of a
// farm, which could let one remove the other's file, out of reach.
const std::string& hostTag() {
    static const std::string tag = [] {
        char name[HOST_NAME_MAX + 1] = {};
        ::gethostname(name, sizeof name - 1);
        uint64_t hash = 14695981039346656037ull;
        for (const char* c = name; *c; ++c) hash = (hash ^ static_cast<unsigned char>(*c)) * 1099511628211ull;
        return hex(hash, kHostDigits);
    }();
    return tag;
}

// `text` cut to at most `bytes` bytes, never inside a UTF-8 sequence.
std::string utf8Prefix(const std::string& text, size_t bytes) {
    if (text.size() <= bytes) return text;
    while (bytes > 0 && (static_cast<unsigned char>(text[bytes]) & 0xC0) == 0x80) --bytes;
    return text.substr(0, bytes);
}

// .filmcomp-tmp-HOST-PID-RANDOM-STEM.EXT within `nameMax` bytes: the extension is kept (OIIO
// picks the format by it) and the stem shortened as needed.
std::string temporaryName(const fs::path& target, size_t nameMax, uint32_t random) {
    const std::string fixed = kPrefix + hostTag() + "-" + std::to_string(::getpid()) + "-" +
                              hex(random, kRandomDigits) + "-";
    const size_t room = nameMax > fixed.size() ? nameMax - fixed.size() : 0;
    const std::string extension = utf8Prefix(target.extension().string(), room);
    return fixed + utf8Prefix(target.stem().string(), room - extension.size()) + extension;
}

size_t nameMax(const fs::path& folder) {
    const long max = ::pathconf(folder.empty() ? "." : folder.c_str(), _PC_NAME_MAX);
    return max > 0 ? size_t(max) : 255;
}

bool allOf(const std::string& text, int (*is)(int)) {
    for (char c : text)
        if (!is(static_cast<unsigned char>(c))) return false;
    return true;
}

// The process id in a leftover's name if the leftover is this host's, else 0.
pid_t leftoverOfThisHost(const std::string& name) {
    const std::string start = kPrefix + hostTag() + "-";
    if (name.compare(0, start.size(), start) != 0) return 0;
    const size_t pidEnd = name.find('-', start.size());
    if (pidEnd == std::string::npos) return 0;
    const std::string pid = name.substr(start.size(), pidEnd - start.size());
    const std::string random = name.substr(pidEnd + 1, kRandomDigits);
    const size_t randomEnd = pidEnd + 1 + kRandomDigits;
    // At most 9 digits: within pid_t, and beyond any pid_max.
    const bool ours = !pid.empty() && pid.size() <= 9 && allOf(pid, std::isdigit) && random.size() == kRandomDigits &&
                      allOf(random, std::isxdigit) && randomEnd < name.size() && name[randomEnd] == '-';
    return ours ? pid_t(std::stol(pid)) : 0;
}

// Removes what processes of this host that no longer exist left in `folder`. A live process
// (kill answers, or refuses with EPERM) keeps its file: it may be writing it right now.
void removeStaleLeftovers(const fs::path& folder) {
    std::error_code ec;
    for (fs::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end; it.increment(ec)) {
        const pid_t pid = leftoverOfThisHost(it->path().filename().string());
        if (pid <= 0 || pid == ::getpid()) continue;
        std::error_code statusError;
        if (it->symlink_status(statusError).type() != fs::file_type::regular) continue;
        if (::kill(pid, 0) == -1 && errno == ESRCH) ::unlink(it->path().c_str());
    }
}

// The temporaries in flight, for the signal handlers. A handler may interrupt any code, even an
// update of this table, and may only use async-signal-safe operations: so fixed storage and
// lock-free atomics, no locks. Each slot is a sequence lock: `version` is odd while its path
// changes, and the handler only trusts a path it read between two equal even versions.
struct Slot {
    std::atomic<bool> taken{false};  // owned by one TemporaryOutput
    std::atomic<unsigned> version{0};
    std::atomic<char> path[PATH_MAX] = {};  // "" = nothing to remove
};
static_assert(std::atomic<char>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free &&
                  std::atomic<bool>::is_always_lock_free,
              "the signal handler needs lock-free atomics");
// More outputs in flight at once than this go uncovered; stale cleanup still removes them later.
Slot g_slots[64];
// Set by a handler before it removes the temporaries: the process is ending.
std::atomic<bool> g_dying{false};

void setSlotPath(Slot& slot, const std::string& path) {
    const unsigned version = slot.version.load(std::memory_order_relaxed);
    slot.version.store(version + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (size_t i = 0; i < path.size(); ++i) slot.path[i].store(path[i], std::memory_order_relaxed);
    slot.path[path.size()].store('\0', std::memory_order_relaxed);
    slot.version.store(version + 2, std::memory_order_release);
}

int claimSlot(const std::string& path) {
    std::error_code ec;
    // Absolute, so the handler finds the file even after the program changed its folder.
    const std::string absolute = fs::absolute(path, ec).string();
    if (ec || absolute.size() >= PATH_MAX) return -1;
    for (int i = 0; i < int(std::size(g_slots)); ++i)
        if (!g_slots[i].taken.exchange(true, std::memory_order_acquire)) {
            setSlotPath(g_slots[i], absolute);
            return i;
        }
    return -1;
}

void releaseSlot(int i) {
    if (i < 0) return;
    setSlotPath(g_slots[i], "");
    g_slots[i].taken.store(false, std::memory_order_release);
}

extern "C" void removeTemporariesAndDie(int number) {
    g_dying.store(true);
    for (Slot& slot : g_slots) {
        const unsigned version = slot.version.load(std::memory_order_acquire);
        if (version % 2) continue;  // interrupted mid-change: not created yet, or already removed
        char path[PATH_MAX];
        for (size_t i = 0; i < PATH_MAX; ++i)
            if (!(path[i] = slot.path[i].load(std::memory_order_relaxed))) break;
        path[PATH_MAX - 1] = '\0';
        std::atomic_thread_fence(std::memory_order_acquire);
        if (slot.version.load(std::memory_order_relaxed) == version && path[0]) ::unlink(path);
    }
    // The default action once this handler returns: the process ends by the signal as if we had
    // never caught it (it stays blocked until then).
    ::signal(number, SIG_DFL);
    ::raise(number);
}

// Set by cancelOnSignal(): the first signal cancels it instead of ending the process.
std::atomic<CancelToken*> g_cancelToken{nullptr};
std::atomic<int> g_cancellingSignal{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<CancelToken*>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

extern "C" void cancelOrDie(int number) {
    int none = 0;
    CancelToken* token = g_cancelToken.load();
    if (token && g_cancellingSignal.compare_exchange_strong(none, number)) {
        token->cancel();
        return;
    }
    removeTemporariesAndDie(number);
}

// Handlers for kSignals, where they are at their default action (so an ignored SIGHUP under
// nohup stays ignored).
void install(void (*handler)(int)) {
    struct sigaction action {};
    action.sa_handler = handler;
    sigemptyset(&action.sa_mask);
    // One handler at a time: a second signal waits, then ends the process by default.
    for (int number : kSignals) sigaddset(&action.sa_mask, number);
    for (int number : kSignals) {
        struct sigaction current {};
        if (::sigaction(number, nullptr, &current) != 0) continue;
        const bool isDefault = !(current.sa_flags & SA_SIGINFO) && current.sa_handler == SIG_DFL;
        if (isDefault) ::sigaction(number, &action, nullptr);
    }
}

// Where the file goes: `target`, or the file it is a link to, so that a link stays a link.
std::string destinationOf(const std::string& target) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(target, ec))) return target;
    const fs::path linked = fs::canonical(target, ec);
    // A link to nothing is replaced: nothing it pointed at can be lost.
    return ec ? target : linked.string();
}

}  // namespace

TemporaryOutput::TemporaryOutput(const std::string& target) : target_(target), destination_(destinationOf(target)) {
    const fs::path file(destination_);
    const fs::path folder = file.parent_path();
    std::error_code ec;
    if (!folder.empty()) fs::create_directories(folder, ec);
    if (ec) throw Error(cannotWrite(target, ec.message()));
    // Known before the image is encoded, rather than from the final rename.
    struct stat existing {};
    if (::stat(destination_.c_str(), &existing) == 0 && S_ISDIR(existing.st_mode))
        throw Error(cannotWrite(target, systemMessage(EISDIR)));
    removeStaleLeftovers(folder);

    const size_t maxName = nameMax(folder);
    std::random_device random;
    for (int attempt = 0;; ++attempt) {
        path_ = (folder / temporaryName(file.filename(), maxName, random())).string();
        // Claimed before the file exists, so that no moment goes uncovered.
        signalSlot_ = claimSlot(path_);
        const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            // A handler on another thread may have swept the table just before the file existed:
            // then it is ours to remove (the process is ending anyway).
            if (g_dying.load()) ::unlink(path_.c_str());
            file_ = ::fdopen(fd, "w+b");
            if (file_) {
                const std::string link = "/proc/self/fd/" + std::to_string(fd);
                reopenPath_ = ::access(link.c_str(), F_OK) == 0 ? link : path_;
                return;
            }
        }
        const int error = errno;
        if (fd >= 0) {
            ::close(fd);
            ::unlink(path_.c_str());
        }
        releaseSlot(signalSlot_);
        signalSlot_ = -1;
        // EEXIST: the same random name in the same process, or a stranger's file; draw again.
        if (error != EEXIST || attempt == 8) throw Error(cannotWrite(target, systemMessage(error)));
    }
}

TemporaryOutput::~TemporaryOutput() {
    if (file_) std::fclose(file_);
    // Removed before the handlers forget it: a signal in between still finds it.
    if (!committed_) ::unlink(path_.c_str());
    releaseSlot(signalSlot_);
}

void TemporaryOutput::commit() {
    // Once closed (a commit that failed), what the file holds is not known to be complete.
    if (!file_) throw Error(cannotWrite(target_, "its temporary file was already closed"));
    // A failed write earlier leaves only the error flag; errno 0 then becomes EIO.
    errno = 0;
    int error = std::fflush(file_) != 0 || std::ferror(file_) ? (errno ? errno : EIO) : 0;
    if (std::fclose(std::exchange(file_, nullptr)) != 0 && !error) error = errno;
    if (error) throw Error(cannotWrite(target_, systemMessage(error)));
    if (::rename(path_.c_str(), destination_.c_str()) != 0) throw Error(cannotWrite(target_, systemMessage(errno)));
    committed_ = true;
    releaseSlot(signalSlot_);
    signalSlot_ = -1;
}

void writeFileAtomically(const std::string& target, const std::string& contents) {
    TemporaryOutput temporary(target);
    if (std::fwrite(contents.data(), 1, contents.size(), temporary.file()) != contents.size())
        throw Error(cannotWrite(target, systemMessage(errno)));
    temporary.commit();
}

void removeTemporaryOutputsOnSignal() { install(removeTemporariesAndDie); }

void cancelOnSignal(CancelToken& token) {
    g_cancelToken.store(&token);
    install(cancelOrDie);
}

int cancellingSignal() { return g_cancellingSignal.load(); }

std::string whyCannotWrite(const std::string& target) {
    std::error_code ec;
    // A link to a file stays a link: the file it points to is what gets replaced.
    fs::path destination = target;
    if (fs::is_symlink(fs::symlink_status(target, ec))) {
        const fs::path linked = fs::canonical(target, ec);
        if (!ec) destination = linked;
    }
    if (fs::is_directory(fs::status(destination, ec))) return std::strerror(EISDIR);
    // The nearest folder that exists is where the missing ones, or the file, will be created.
    fs::path existing = destination.parent_path().empty() ? fs::path(".") : destination.parent_path();
    fs::file_status status;
    while (!fs::exists(status = fs::status(existing, ec))) {
        const fs::path up = existing.parent_path().empty() ? fs::path(".") : existing.parent_path();
        if (up == existing) return "";  // not even "." exists: left to TemporaryOutput
        existing = up;
    }
    if (!fs::is_directory(status))
        return std::string(std::strerror(ENOTDIR)) + " ('" + existing.string() + "' is not a folder)";
    // As the process's effective ids, which are what creating the file is checked against.
    if (::faccessat(AT_FDCWD, existing.c_str(), W_OK | X_OK, AT_EACCESS) != 0)
        return std::string(std::strerror(errno)) + " (cannot create files in '" + existing.string() + "')";
    return "";
}


}  // namespace filmcomp
