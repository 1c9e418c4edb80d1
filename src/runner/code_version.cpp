#include "stablebc/runner/code_version.h"

#include "stablebc_commit.h"  // generated at every build (cmake/WriteCommit.cmake)

namespace stablebc::experiments {

std::string code_version() { return std::string(STABLEBC_VERSION) + " " + STABLEBC_COMMIT; }

}  // namespace stablebc::experiments
