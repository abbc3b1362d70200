#!/bin/bash
# make refuses a BUILD directory that CMake configured from another source tree (a clone
# whose build/ links to another clone's), instead of building and testing that tree.
# Usage: build_dir_test.sh SOURCE_DIR
set -u
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); else echo "FAILED: ${FUNCNAME[1]:-main}: $*"; fail=$((fail + 1)); fi; }

# No cache yet: nothing to check.
mkdir "$tmp/empty"
bash "$src/ci/check_build_dir.sh" "$tmp/empty" "$src"; check [ $? -eq 0 ]

# A cache of this tree (reached through a symlink) is accepted.
mkdir "$tmp/ours" && ln -s "$src" "$tmp/src-link"
echo "CMAKE_HOME_DIRECTORY:INTERNAL=$tmp/src-link" > "$tmp/ours/CMakeCache.txt"
bash "$src/ci/check_build_dir.sh" "$tmp/ours" "$src"; check [ $? -eq 0 ]

# Another tree's cache: refused by the script and by make, whatever the cache's age.
mkdir -p "$tmp/other-src" "$tmp/theirs"
echo "CMAKE_HOME_DIRECTORY:INTERNAL=$tmp/other-src" > "$tmp/theirs/CMakeCache.txt"
out=$(bash "$src/ci/check_build_dir.sh" "$tmp/theirs" "$src" 2>&1); rc=$?
check [ $rc -eq 2 ]
check grep -q "configured from $tmp/other-src, not from this tree" <<< "$out"
for age in 2000-01-01 2100-01-01; do
  touch -d "$age" "$tmp/theirs/CMakeCache.txt"
  out=$(make -C "$src" --no-print-directory BUILD="$tmp/theirs" build 2>&1); rc=$?
  check [ $rc -ne 0 ]
  check grep -q "configured from $tmp/other-src" <<< "$out"
  check [ ! -e "$tmp/theirs/Makefile" ]
done

# Not a CMake cache at all.
mkdir "$tmp/junk" && echo "hello" > "$tmp/junk/CMakeCache.txt"
bash "$src/ci/check_build_dir.sh" "$tmp/junk" "$src" 2>/dev/null; check [ $? -eq 2 ]

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
