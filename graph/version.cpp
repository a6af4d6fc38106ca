#include <filmcomp/version.h>

namespace filmcomp {

const char* version() { return FILMCOMP_VERSION_STRING; }

}  // namespace filmcomp
