// forage's version and the git commit it was built from, for --version and manifests.
#pragma once

namespace forage {
inline constexpr const char* kForageVersion = "0.2.0";
extern const char* const kForageGitCommit;  // "<sha>[-dirty]", or "unknown"
}  // namespace forage
