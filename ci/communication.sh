#!/usr/bin/env bash
# The communication study's runs (docs/communication-plan.md), all from one clean commit:
# COMMIT, checked out in a worktree under BUILD and built there, so that every run records
# it whatever main holds when the study resumes. Resumable: complete runs are skipped.
#   ci/communication.sh BUILD JOBS COMMIT
# channel.toml runs first and alone, so that its perfect cell's runs are complete before
# the other suites look for copies of them.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1 jobs=$2 commit=${3:-}
plan=suites/communication/plan/plan.toml
fail() { echo "communication: $*" >&2; exit 2; }

[ -n "$commit" ] || fail "COMMUNICATION_COMMIT is not set: every run of the study is built \
from one commit; set it in the Makefile to a clean commit of this tree (git rev-parse HEAD) \
and commit that, or pass make communication COMMUNICATION_COMMIT=SHA"
# A full hash: a name such as HEAD or main would move between sessions.
[[ $commit =~ ^[0-9a-f]{40}$ ]] || fail "COMMUNICATION_COMMIT is '$commit', not a full \
40-digit commit hash (git rev-parse HEAD): a name or a short hash can come to mean another commit"
full=$(git rev-parse --verify --quiet "$commit^{commit}") || fail "$commit is no commit of this repository"
plan_commit=$(git log -1 --format=%H -- "$plan")
[ -n "$plan_commit" ] || fail "$plan is not committed: commit the plan before its runs"
git merge-base --is-ancestor "$plan_commit" "$full" ||
  fail "$commit does not contain the plan's commit $plan_commit: its runs would not count"
# The suites are the plan's: the report checks every run's config against this tree's.
git diff --quiet "$full" -- suites/communication ||
  fail "suites/communication differs between $commit and this tree: a changed suite is a new plan"

tree=$build/communication-$full
bash ci/build_commit.sh communication "$tree" "$full" "$jobs"
forage=$tree/build/forage

suites=$tree/suites/communication
estimate=$("$forage" list "$suites/channel.toml" "$suites/limits.toml" "$suites/sparse.toml" \
  --jobs "$jobs")
echo "$estimate"
echo "== communication: ${estimate##*$'\n'}"
"$forage" run "$suites/channel.toml" --root results --jobs "$jobs"
"$forage" run "$suites/limits.toml" "$suites/sparse.toml" --root results --jobs "$jobs"
