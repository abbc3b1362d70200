#!/usr/bin/env bash
# Builds forage at one commit, in a worktree of its own at TREE (unless TREE/build/forage is
# there already), and refuses a binary whose version is not a clean build of that commit:
# every run of a study then records it, whatever the main tree holds.
#   ci/build_commit.sh NAME TREE COMMIT JOBS     NAME: the study, for the messages;
#                                                COMMIT: a full 40-digit hash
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
version=$("$tree/build/forage" --version) || {
  echo "$name: $tree/build/forage --version failed" >&2
  exit 2
}
first=${version%%$'\n'*}
if [[ $first != *"($commit)" ]]; then
  echo "$name: $tree/build/forage is '$first', not a clean build of $commit" >&2
  exit 2
fi
