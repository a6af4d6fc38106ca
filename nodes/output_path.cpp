#include "nodes/output_path.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace filmcomp::nodes {

namespace fs = std::filesystem;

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

}  // namespace filmcomp::nodes
