#!/usr/bin/env bash
# Builds forage at one commit, in a worktree of its own at TREE (unless TREE/build/forage is
# there already), and refuses a binary that is not clean: every run of a study then records
# that commit, whatever the main tree holds.
#   ci/build_commit.sh NAME TREE COMMIT JOBS     NAME: the study, for the messages
set -euo pipefail
name=$1 tree=$2 commit=$3 jobs=$4
if [ ! -x "$tree/build/forage" ]; then
  echo "== $name: building $commit in $tree"
  rm -rf "$tree"
  git worktree prune
  git worktree add --detach "$tree" "$commit" > /dev/null
  cmake -S "$tree" -B "$tree/build" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$tree/build" -j "$jobs" --target forage > /dev/null
fi
if "$tree/build/forage" --version | head -n 1 | grep -Eq -- '-dirty|unknown'; then
  echo "$name: $tree/build/forage is not built from a clean commit" >&2
  exit 2
fi
