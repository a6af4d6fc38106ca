#pragma once
// Every output (images, --stats JSON) is written under a temporary name beside its target and
// renamed over it once complete: a failed or interrupted write never leaves a half file behind
// and never destroys the previous one.
#include <filmcomp/api.h>

#include <cstdio>
#include <string>

namespace filmcomp {

class CancelToken;

// A temporary file beside `target`, removed unless committed. Its name keeps the target's
// extension (OpenImageIO picks the format by it), stays within NAME_MAX however long the
// target's name is, and is recognisable as filmcomp's, with the host and process that made it:
//   .filmcomp-tmp-HOST-PID-RANDOM-STEM.EXT
// (HOST: 12 hex digits hashing the host name; PID in decimal; RANDOM: 8 hex digits; STEM: as much
// of the target's stem as fits). A target that is a link to a file stays a link: the file it
// points to is replaced. Creating one creates the missing folders and removes, in that
// folder, the leftovers of processes of this host that are gone (killed by SIGKILL, say); never
// those of other hosts sharing the folder, of live processes, or anything else.
class FILMCOMP_API TemporaryOutput {
public:
    explicit TemporaryOutput(const std::string& target);  // creates the file, empty; throws Error
    ~TemporaryOutput();                                    // removes the file unless committed
    TemporaryOutput(const TemporaryOutput&) = delete;
    TemporaryOutput& operator=(const TemporaryOutput&) = delete;

    const std::string& path() const { return path_; }
    const std::string& target() const { return target_; }
    // The file, open for writing (and reading). Write through it or reopenPath(), never by
    // opening path(): a signal handler may remove the file from another thread at any moment,
    // and opening the name again would create a file nothing removes.
    std::FILE* file() const { return file_; }
    // For libraries that open files themselves (OpenImageIO): a name that opens file() itself,
    // even once removed ("/proc/self/fd/N"; path() where /proc is missing).
    const std::string& reopenPath() const { return reopenPath_; }
    // Closes the file, reporting what only shows then (a full disk, a file size limit, NFS), and
    // renames it over the target; throws Error naming the target.
    void commit();

private:
    std::string target_;
    std::string destination_;  // target_, or the file it is a link to
    std::string path_;
    std::string reopenPath_;
    std::FILE* file_ = nullptr;
    bool committed_ = false;
    int signalSlot_ = -1;  // its entry in the table the signal handlers clean up, -1 = none
};

// `contents` into `target` through a TemporaryOutput; throws Error naming the target.
// Why `target` could not be written as TemporaryOutput writes it (the folders it lacks created,
// a file made beside it, then renamed over it), e.g. "Is a directory"; "" when nothing in the way
// shows. Looks only: creates and changes nothing, so `validate` reports what `render` would, and
// a render fails before it computes anything. What only trying shows (a full disk, a file system
// that refuses the name) is still TemporaryOutput's to report.
FILMCOMP_API std::string whyCannotWrite(const std::string& target);

FILMCOMP_API void writeFileAtomically(const std::string& target, const std::string& contents);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every TemporaryOutput still in
// flight, then end the process by the same signal (so the shell sees 130, 143...). A signal that
// is ignored (SIGHUP under nohup) or already has a handler of the program is left as it is.
FILMCOMP_API void removeTemporaryOutputsOnSignal();

// The same handlers, but the first of those signals only cancels `token` (which must outlive the
// handlers), so renders unwind by themselves: tiles stop, temporaries go, and the program then
// ends by cancellingSignal(). A second signal, should a render not stop, ends the process as
// removeTemporaryOutputsOnSignal() does.
FILMCOMP_API void cancelOnSignal(CancelToken& token);
FILMCOMP_API int cancellingSignal();  // the signal that cancelled `token`, 0 = none

}  // namespace filmcomp
