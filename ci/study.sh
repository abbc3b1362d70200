#!/usr/bin/env bash
# The confirmatory study's runs (docs/confirmatory-plan.md), all from one clean commit: the
# commit that last changed suites/confirmatory/plan.toml. That commit is checked out in a
# worktree under BUILD and built there, so every run records it, whatever main holds now.
# Resumable: complete runs are skipped.
#   ci/study.sh BUILD JOBS STAGE   STAGE: estimate | tuning | primary | tuned | timing
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1 jobs=$2 stage=$3
plan=suites/confirmatory/plan.toml

commit=$(git log -1 --format=%H -- "$plan")
if [ -z "$commit" ]; then
  echo "study: $plan is not committed: commit the plan before its runs" >&2
  exit 2
fi
if ! git diff --quiet "$commit" -- "$plan"; then
  echo "study: $plan differs from its commit $commit: a changed plan is a new plan" >&2
  exit 2
fi
# The plan's suites are part of it: the report checks every run's config against them.
for f in sharing approaches timing tuning; do
  if ! git diff --quiet "$commit" -- "suites/confirmatory/$f.toml"; then
    echo "study: suites/confirmatory/$f.toml differs from the plan's commit $commit" >&2
    exit 2
  fi
done

tree=$build/study-$commit
bash ci/build_commit.sh study "$tree" "$commit" "$jobs"
forage=$tree/build/forage

suites=$tree/suites/confirmatory
primary="$suites/sharing.toml $suites/approaches.toml"
case $stage in
  estimate)
    echo "== tuning:  $("$forage" list "$suites/tuning.toml" --jobs "$jobs" | tail -n 1)"
    echo "== primary: $("$forage" list $primary --jobs "$jobs" | tail -n 1)"
    echo "== timing:  $("$forage" list "$suites/timing.toml" --jobs 1 | tail -n 1)"
    ;;
  tuning)
    "$forage" run "$suites/tuning.toml" --root results --jobs "$jobs"
    ;;
  primary)
    # shellcheck disable=SC2086
    "$forage" run $primary --root results --jobs "$jobs"
    ;;
  tuned)
    # Written by `python3 -m forage_report tuning` after the plan's commit: main's copy, whose
    # plan = "plan.toml" is main's plan, checked above to be the committed one.
    if [ -f suites/confirmatory/tuned-cells.toml ]; then
      "$forage" run suites/confirmatory/tuned-cells.toml --root results --jobs "$jobs"
    else
      echo "== study: no tuned cells (tuning kept the primary rate, or has not run)"
    fi
    ;;
  timing)
    # One round at a time, every approach in it, one run at a time: a quiet machine.
    for seed in $(/usr/bin/python3 -c 'import sys, tomllib
print(*tomllib.load(open(sys.argv[1], "rb"))["timing"]["seeds"])' "$plan"); do
      "$forage" run "$suites/timing.toml" --root results --jobs 1 --seeds "$seed"
    done
    ;;
  *)
    echo "study: unknown stage '$stage' (estimate, tuning, primary, tuned, timing)" >&2
    exit 2
    ;;
esac
