#include "train/version.h"

#include "git_commit.h"  // generated at every build by cmake/git_commit.cmake

namespace forage {
const char* const kForageGitCommit = FORAGE_GIT_COMMIT;
}  // namespace forage
