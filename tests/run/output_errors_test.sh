#!/usr/bin/env bash
# Output that cannot be written ends with a clear error, a non-zero exit, and earlier
# results left intact: a directory on a read-only file system, a parent that is a file,
# and a full disk simulated with a file-size limit (ulimit -f).
# Usage: output_errors_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"

# One short run of the tiny suite.
suite=$work/one.toml
sed 's/^seeds = .*/seeds = [0]/' "$repo/tests/data/tiny.toml" > "$suite"
only=sharing/seed-0

# A read-only file system (/proc).
"$forage" run "$suite" --out /proc/forage-results --only "$only" > "$work/ro.out" 2>&1
rc=$?
check "read-only: exit 2, a bad option" test $rc -eq 2
check "read-only: message names the directory" grep -q "cannot create directory /proc/forage-results" "$work/ro.out"

# A parent that is a file.
touch "$work/file"
"$forage" run "$suite" --out "$work/file/results" --only "$only" > "$work/nd.out" 2>&1
rc=$?
check "not a directory: exit 2, a bad option" test $rc -eq 2
check "not a directory: message" grep -q "Not a directory" "$work/nd.out"
"$forage" run "$suite" --out "$work/file" --only "$only" > "$work/isfile.out" 2>&1
check "--out a file: exit 2" test $? -eq 2
check "--out a file: says so" grep -q "exists and is not a directory" "$work/isfile.out"
ln -s "$work/nowhere" "$work/dangling"
"$forage" run "$suite" --out "$work/dangling" --only "$only" > "$work/dangling.out" 2>&1
check "--out a dangling symlink: exit 2" test $? -eq 2
check "--out a dangling symlink: says so" grep -q "is a symbolic link to nothing" "$work/dangling.out"
check "--out a dangling symlink: nothing made" test ! -e "$work/nowhere"
# A refused run leaves no directory (here: more memory than --max-memory allows).
"$forage" run "$suite" --out "$work/refused" --only "$only" --max-memory 1K > /dev/null 2>&1
check "refused run: exit 1" test $? -eq 1
check "refused run: no directory made" test ! -e "$work/refused"

# A full disk: earlier complete results survive a failed rerun.
"$forage" run "$suite" --out "$work/res" --only "$only" > /dev/null 2>&1
check "first run complete" grep -q '"status": "complete"' "$work/res/sharing/seed-0/manifest.json"
before=$(cat "$work/res/sharing/seed-0"/*.csv | md5sum)
sed 's/^adversaries = .*/adversaries = 2/' "$suite" > "$work/changed.toml"  # another config: reruns (--force)
(ulimit -f 1; "$forage" run "$work/changed.toml" --out "$work/res" --only "$only" --force) > "$work/full.out" 2>&1
rc=$?
check "full disk: non-zero exit" test $rc -ne 0
check "full disk: message says why" grep -q "File too large" "$work/full.out"
after=$(cat "$work/res/sharing/seed-0"/*.csv | md5sum)
check "full disk: earlier results intact" test "$before" = "$after"
check "full disk: no temporary directory left" test -z "$(ls -A "$work/res/sharing" | grep tmp)"
"$forage" status "$work/res" "$work/changed.toml" > "$work/full-status.out" 2>&1
check "full disk: status says failed, with the error" grep -q "^sharing/seed-0 *failed *forage run: .*File too large" "$work/full-status.out"
"$forage" run "$work/changed.toml" --out "$work/res" --only "$only" --force > /dev/null 2>&1
check "full disk, then room: the run completes and its failure is cleared" test ! -e "$work/res/sharing/.seed-0.failed"

# A run whose cell path cannot be written is refused before any run trains: its error is
# the first thing said, and the other runs still run.
mkdir -p "$work/part"
touch "$work/part/marl"  # a file where the marl cell's directory would go
"$forage" run "$suite" --out "$work/part" --jobs 1 --only marl/seed-0 --only sharing/seed-0 > "$work/part.out" 2>&1
rc=$?
check "unwritable cell: exit 1" test $rc -eq 1
check "unwritable cell: refused first, before any training" \
  grep -q "^forage: run marl/seed-0 refused: cannot create directory" <(head -n 1 "$work/part.out")
check "unwritable cell: the other run done" grep -q "^done sharing/seed-0" "$work/part.out"

# A copy (a cell with the same config as another) whose directory cannot be written is
# refused before the training too, not when the copy is made after it.
cat > "$work/copies.toml" <<'TOML'
[env]
size = 12
radius = 3
steps = 10
allies = 1
adversaries = 1
[run]
lifetimes = 1
episodes_per_lifetime = 1
eval_episodes = 1
[dqn]
warmup = 4
batch_size = 2
replay_capacity = 50
[[sweep]]
name = ["first", "second"]
"reward.collect" = [1.0, 1.0]
TOML
mkdir -p "$work/copy"
touch "$work/copy/second"  # a file where the copy's cell directory would go
"$forage" run "$work/copies.toml" --out "$work/copy" --jobs 1 > "$work/copy.out" 2>&1
rc=$?
check "unwritable copy: exit 1" test $rc -eq 1
check "unwritable copy: refused first, before any training" \
  grep -q "^forage: run second/seed-0 refused: cannot create directory" <(head -n 1 "$work/copy.out")
check "unwritable copy: its source still ran" grep -q "^done first/seed-0" "$work/copy.out"

finish
