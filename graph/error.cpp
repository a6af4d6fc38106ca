#include <filmcomp/error.h>

namespace filmcomp {

std::string SourceLocation::str() const {
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

namespace {
std::string compose(const std::string& message, const SourceLocation& where, const std::string& nodeId) {
    std::string text;
    if (!where.str().empty()) text += where.str() + ": ";
    if (!nodeId.empty()) text += "node '" + nodeId + "': ";
    return text + message;
}
}  // namespace

Error::Error(const std::string& message, SourceLocation where, std::string nodeId)
    : std::runtime_error(compose(message, where, nodeId)),
      message_(message),
      where_(std::move(where)),
      nodeId_(std::move(nodeId)) {}

Error Error::withContext(const std::string& nodeId, const SourceLocation& where) const {
    return Error(message_, where_.known() ? where_ : where,
                 nodeId_.empty() ? nodeId : nodeId_);
}

std::string listed(const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
    return text;
}

}  // namespace filmcomp
