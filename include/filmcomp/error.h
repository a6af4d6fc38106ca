#pragma once
// Errors are exceptions carrying where in a scene file they come from, so every message the user
// sees reads "scene.yaml:12:5: node 'blur': ...". Code built without a scene file leaves the
// location empty and the message still names the node.
#include <filmcomp/api.h>
#include <stdexcept>
#include <string>
#include <vector>

namespace filmcomp {

struct FILMCOMP_API SourceLocation {
    std::string file;
    int line = 0;    // 1-based; 0 = unknown
    int column = 0;  // 1-based; 0 = unknown
    // Given on the command line (--set) rather than in a file: relative paths in it are relative
    // to the current folder, not the scene's.
    bool commandLine = false;

    // Anything to show: a file position, or a named origin such as "--set blur.size".
    bool known() const { return line > 0 || !file.empty(); }
    std::string str() const;  // "file:line:column", or "" when unknown
};

class FILMCOMP_API Error : public std::runtime_error {
public:
    Error(const std::string& message, SourceLocation where = {}, std::string nodeId = {});

    const std::string& message() const { return message_; }
    const SourceLocation& where() const { return where_; }
    const std::string& nodeId() const { return nodeId_; }

    // The same error, attributed to a node and/or a location if it had none yet.
    Error withContext(const std::string& nodeId, const SourceLocation& where) const;

private:
    std::string message_;
    SourceLocation where_;
    std::string nodeId_;
};

// "a, b, c": the names an error message lists (known keys, choices, colour spaces).
FILMCOMP_API std::string listed(const std::vector<std::string>& names);

// A render stopped because it was asked to (RenderOptions::cancel): not a fault of the scene.
class FILMCOMP_API Cancelled : public Error {
public:
    Cancelled() : Error("the render was cancelled") {}
};

}  // namespace filmcomp
