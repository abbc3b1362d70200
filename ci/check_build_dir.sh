#!/bin/bash
# A build directory belongs to the source tree CMake configured it from: make in another
# tree (a clone whose build/ links to this one) would rebuild and test that other tree's
# sources. Refuse, and say what to do instead.
# Usage: bash ci/check_build_dir.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
source=$(cd "$2" && pwd -P)
cache=$build/CMakeCache.txt
[ -e "$cache" ] || exit 0
configured=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$cache")
if [ -z "$configured" ]; then
  echo "error: $cache has no CMAKE_HOME_DIRECTORY: not a CMake cache; remove $build or name another with BUILD=DIR" >&2
  exit 2
fi
configured_real=$(cd "$configured" 2>/dev/null && pwd -P || echo "$configured")
if [ "$configured_real" != "$source" ]; then
  cat >&2 <<MSG
error: $build was configured from $configured, not from this tree ($source).
  A build directory serves the one source tree it was configured from, so make here would
  build and test that tree's code. Either run make in $configured, or give this tree its
  own build directory: make BUILD=build-here ... (a fresh one; docs/reproducing.md).
MSG
  exit 2
fi
