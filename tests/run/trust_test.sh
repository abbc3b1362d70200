#!/usr/bin/env bash
# What is on disk is never trusted without checking it, and never overwritten unless
# forage wrote it, and forage status's exit codes say so:
#  - a damaged run (a file deleted or emptied, a truncated manifest) is "damaged" in
#    forage status and rerun by forage run;
#  - two suite files with one suite name in one invocation are an error naming both;
#    the same file twice is one suite (no run copied onto itself);
#  - a run directory of another config is refused without --force;
#  - a user's file or folder at a run's path is never replaced, nor a directory holding
#    anything its forage manifest does not list;
#  - a failed copy is a failed run (exit 1);
#  - forage status exits 1 while runs are missing or damaged, 2 for a regular file.
# Usage: trust_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"
cd "$repo"
suite=$work/tiny.toml
sed 's/^seeds = .*/seeds = [0]/' tests/data/tiny.toml > "$suite"
out=$work/res
run=$out/sharing/seed-0
"$forage" run "$suite" --out "$out" --only sharing/seed-0 > /dev/null 2>&1
check "first run" test -f "$run/manifest.json"
"$forage" status "$out" "$suite" > "$work/st0" 2>&1
check "status: exit 1 while runs are missing" test $? -eq 1
check "status: the done run" grep -q "^sharing/seed-0 *done" "$work/st0"

damage() {  # damage NAME COMMAND...: damage the run, expect status and run to see it
  local name=$1
  shift
  "$@"
  "$forage" status "$out" "$suite" > "$work/st-$name" 2>&1
  check "$name: status says damaged" grep -q "^sharing/seed-0 *damaged" "$work/st-$name"
  "$forage" run "$suite" --out "$out" --only sharing/seed-0 > "$work/run-$name" 2>&1
  check "$name: run exits 0" test $? -eq 0
  check "$name: run says it reruns" grep -q "rerun sharing/seed-0: damaged" "$work/run-$name"
  "$forage" status "$out" "$suite" > "$work/st2-$name" 2>&1
  check "$name: done again" grep -q "^sharing/seed-0 *done" "$work/st2-$name"
}
damage "deleted train.csv" rm "$run/train.csv"
damage "emptied eval.csv" truncate -s 0 "$run/eval.csv"
# A truncated manifest proves nothing: the directory is left as it is, with an error.
cp "$run/manifest.json" "$work/manifest.good"
truncate -s 400 "$run/manifest.json"
"$forage" status "$out" "$suite" > "$work/st-truncated" 2>&1
check "truncated manifest: status says damaged" grep -q "^sharing/seed-0 *damaged" "$work/st-truncated"
"$forage" run "$suite" --out "$out" --only sharing/seed-0 > "$work/run-truncated" 2>&1
check "truncated manifest: run refuses, exit 1" test $? -eq 1
check "truncated manifest: says it cannot prove it wrote it" grep -q "is no manifest forage can read" "$work/run-truncated"
check "truncated manifest: left as it is" test "$(stat -c %s "$run/manifest.json")" -eq 400
cp "$work/manifest.good" "$run/manifest.json"
damage "changed number" sed -i '2s/,[0-9]*,/,777,/' "$run/eval.csv"
unlist() {  # train.csv deleted and left out of the manifest's list: still damaged
  rm "$run/train.csv"
  /usr/bin/python3 -c 'import json,sys; p=sys.argv[1]; m=json.load(open(p)); del m["files"]["train.csv"]; json.dump(m, open(p, "w"), indent=2)' "$run/manifest.json"
}
damage "file left out of the list" unlist

# Two files, one suite name.
sed 's/^steps = .*/steps = 21/' "$suite" > "$work/tiny-copy.toml"
"$forage" run "$suite" "$work/tiny-copy.toml" --root "$work/both" > "$work/both.log" 2>&1
check "same suite name: exit 2" test $? -eq 2
check "same suite name: names both files" grep -q "tiny.toml and .*tiny-copy.toml both name their suite 'tiny'" "$work/both.log"
check "same suite name: nothing written" test ! -e "$work/both"

# The same file twice.
"$forage" run "$suite" "$suite" --root "$work/twice" --only tiny/marl/seed-0 > "$work/twice.log" 2>&1
check "same file twice: exit 0" test $? -eq 0
check "same file twice: no copy onto itself" test "$(grep -c "copy" "$work/twice.log")" -eq 0
check "same file twice: no same_as" test "$(grep -c same_as "$work/twice/tiny/marl/seed-0/manifest.json")" -eq 0

"$forage" run "$suite" "$suite" --out "$work/twice-out" --only marl/seed-0 > "$work/twice-out.log" 2>&1
check "same file twice with --out: exit 0" test $? -eq 0

# Another config at the run's path: refused, then replaced with --force.
sha_before=$(grep -o '"config_sha256": "[0-9a-f]*"' "$run/manifest.json")
before=$(md5sum < "$run/eval.csv")
"$forage" run "$work/tiny-copy.toml" --out "$out" --only sharing/seed-0 > "$work/other.log" 2>&1
check "another config: exit 1" test $? -eq 1
check "another config: says --force" grep -q "holds the results of another config.*--force replaces them" "$work/other.log"
check "another config: results kept" test "$(grep -o '"config_sha256": "[0-9a-f]*"' "$run/manifest.json")" = "$sha_before"
check "another config: eval.csv untouched" test "$(md5sum < "$run/eval.csv")" = "$before"

# The same config made under other numerics: one record, one numerics setting.
"$forage" run "$suite" --out "$out" --only sharing/seed-0 --numerics native > "$work/native.log" 2>&1
check "other numerics: exit 1" test $? -eq 1
check "other numerics: says so" grep -q "made under --numerics portable, not --numerics native" "$work/native.log"
"$forage" run "$suite" --seeds 7 --out "$out" > "$work/seeds.log" 2>&1
check "--seeds matching nothing: exit 2" test $? -eq 2
"$forage" run "$work/tiny-copy.toml" --out "$out" --only sharing/seed-0 --force > "$work/force.log" 2>&1
check "--force: exit 0" test $? -eq 0
check "--force: replaced" grep -q '"steps": 21' "$run/manifest.json"

# A user's folder and a user's file at a run's path.
mkdir -p "$work/user/marl/seed-0"
echo "my notes" > "$work/user/marl/seed-0/notes.txt"
"$forage" run "$suite" --out "$work/user" --only marl/seed-0 > "$work/user.log" 2>&1
check "user's folder: exit 1" test $? -eq 1
check "user's folder: says it is not forage's" grep -q "holds no forage manifest" "$work/user.log"
check "user's folder: untouched" test "$(cat "$work/user/marl/seed-0/notes.txt")" = "my notes"
mkdir -p "$work/userfile/marl"
echo "mine" > "$work/userfile/marl/seed-0"
"$forage" run "$suite" --out "$work/userfile" --only marl/seed-0 > "$work/userfile.log" 2>&1
check "user's file: exit 1" test $? -eq 1
check "user's file: untouched" test "$(cat "$work/userfile/marl/seed-0")" = "mine"

# A failed copy: two identical cells, the copy's parent made a file.
cat > "$work/twin.toml" <<EOF
$(sed -n '1,/^\[\[sweep\]\]/p' "$suite" | sed '$d')
[[sweep]]
"run.approach" = ["marl", "marl"]
"run.lifetimes" = [1, 1]
"run.episodes_per_lifetime" = [2, 2]
name = ["a", "b"]
EOF
sed -i 's/^total_episodes = .*/total_episodes = 2/' "$work/twin.toml"
"$forage" validate "$work/twin.toml" > /dev/null 2>&1
check "twin suite valid" test $? -eq 0
"$forage" run "$work/twin.toml" --out "$work/twin" --only a/seed-0 > /dev/null 2>&1
touch "$work/twin/b"
"$forage" run "$work/twin.toml" --out "$work/twin" > "$work/twin.log" 2>&1
check "failed copy: exit 1" test $? -eq 1
check "failed copy: named" grep -q "forage: run b/seed-0 failed" "$work/twin.log"

# Memory: a replay capacity far beyond what the run can store is not allocated; a run
# that cannot fit is refused before anything is allocated, with the estimate.
sed -e 's/^replay_capacity = .*/replay_capacity = 100000000/' "$suite" > "$work/bigreplay.toml"
"$forage" list "$work/bigreplay.toml" > "$work/bigreplay.list" 2>&1
check "huge replay: list estimates MB, not GB" test "$(grep -c ' MB each' "$work/bigreplay.list")" -eq 3
"$forage" run "$work/bigreplay.toml" --out "$work/big" --only marl/seed-0 --max-memory 50M > "$work/big.log" 2>&1
check "over --max-memory: exit 1" test $? -eq 1
check "over --max-memory: the estimate in the message" grep -q "marl/seed-0 refused: it needs about .* MB (replay .*), more than the 50 MB of --max-memory" "$work/big.log"
check "over --max-memory: nothing written" test -z "$(find "$work/big" -name manifest.json 2>/dev/null)"
# Two small runs at once share one process: LibTorch's 300 MB count once, so 400 MB holds
# both (each alone is estimated at about 300 MB).
"$forage" run "$suite" --out "$work/twosmall" --jobs 2 --only sharing/seed-0 --only marl/seed-0 --max-memory 400M > "$work/twosmall.log" 2>&1
check "two small runs in 400 MB: exit 0" test $? -eq 0
check "two small runs in 400 MB: both at once" bash -c "! grep -q 'at once instead of' '$work/twosmall.log'"
sed -e 's/^allies = .*/allies = 10000/' -e 's/^size = .*/size = 4096/' "$suite" > "$work/huge.toml"
# (under an 8 GB address-space limit, so that a broken check cannot exhaust the machine)
(ulimit -v 8000000; "$forage" run "$work/huge.toml" --out "$work/huge" --only sharing/seed-0) > "$work/huge.log" 2>&1
check "huge team: refused" grep -q "sharing/seed-0 refused: it needs about .* GB" "$work/huge.log"

# forage removes only what it can prove it wrote: a foreign manifest.json, a file its
# manifest does not list, or a manifest of another seed keeps the directory as it is.
prove() {  # prove NAME MESSAGE: the prepared $work/mine/marl/seed-0 is refused and kept
  local before
  before=$(cd "$work/mine/marl/seed-0" && find . -type f -exec md5sum {} + | sort)
  "$forage" run "$suite" --out "$work/mine" --only marl/seed-0 > "$work/mine-$1.log" 2>&1
  check "$1: exit 1" test $? -eq 1
  check "$1: says why" grep -q "$2" "$work/mine-$1.log"
  check "$1: every file kept" test "$(cd "$work/mine/marl/seed-0" && find . -type f -exec md5sum {} + | sort)" = "$before"
}
mkdir -p "$work/mine/marl/seed-0"
echo '{"not": "forage"}' > "$work/mine/marl/seed-0/manifest.json"
echo "keep me" > "$work/mine/marl/seed-0/precious.txt"
prove "foreign manifest" "is no manifest forage can read.*move it away"
rm -r "$work/mine"
"$forage" run "$suite" --out "$work/mine" --only marl/seed-0 > /dev/null 2>&1
truncate -s 0 "$work/mine/marl/seed-0/eval.csv"
echo "keep me" > "$work/mine/marl/seed-0/precious.txt"
prove "damaged run with a user's file" "holds what its manifest does not list (precious.txt)"
rm "$work/mine/marl/seed-0/precious.txt"
sed -i 's/"seed": 0,/"seed": 5,/' "$work/mine/marl/seed-0/manifest.json"
prove "manifest of another seed" "says seed 5"
sed -i 's/"seed": 5,/"seed": 0,/' "$work/mine/marl/seed-0/manifest.json"
"$forage" run "$suite" --out "$work/mine" --only marl/seed-0 > "$work/mine-rerun.log" 2>&1
check "damaged run of its own files only: rerun" grep -q "rerun marl/seed-0: damaged" "$work/mine-rerun.log"
echo "keep me" > "$work/mine/marl/seed-0/precious.txt"
"$forage" run "$work/tiny-copy.toml" --out "$work/mine" --only marl/seed-0 --force > "$work/mine-force.log" 2>&1
check "--force with a user's file: exit 1" test $? -eq 1
check "--force with a user's file: kept" test "$(cat "$work/mine/marl/seed-0/precious.txt")" = "keep me"

# Two runners on one --out: the run is made once. The second waits for the first's lock
# file, then skips the run it is making (or finds it complete, if it is already done).
sed -e 's/^steps = .*/steps = 200/' -e 's/^total_episodes = .*/total_episodes = 60/' \
  -e 's/^"run.episodes_per_lifetime" = .*/"run.episodes_per_lifetime" = [20, 60, 60]/' \
  "$suite" > "$work/long.toml"
"$forage" run "$work/long.toml" --out "$work/two" --only marl/seed-0 > "$work/two-a.log" 2>&1 &
first=$!
for _ in $(seq 300); do [ -e "$work/two/marl/.seed-0.lock" ] && break; sleep 0.05; done
"$forage" status "$work/two" > "$work/two-status.log" 2>&1
check "a held lock: status says running" grep -q "^marl/seed-0 *running *a forage process holds its lock" "$work/two-status.log"
"$forage" run "$work/long.toml" --out "$work/two" --only marl/seed-0 > "$work/two-b.log" 2>&1
check "second runner: exit 0" test $? -eq 0
check "second runner: says the first is making it" grep -q "skip marl/seed-0: another forage process is making it" "$work/two-b.log"
wait $first
check "first runner: exit 0" test $? -eq 0
check "the run made once" test "$(cat "$work/two-a.log" "$work/two-b.log" | grep -c "done marl/seed-0")" -eq 1
# A temporary directory of a live unrelated pid and of another host, with the lock free:
# status says interrupted, and run clears them.
mkdir -p "$work/two/centralised/.seed-0.tmp-1@$(hostname -s)" "$work/two/centralised/.seed-0.tmp-1@elsewhere"
( exec 9> "$work/two/centralised/.seed-0.lock" )
"$forage" status "$work/two" > "$work/two-status2.log" 2>&1
check "stale temporaries, lock free: interrupted" grep -q "^centralised/seed-0 *interrupted" "$work/two-status2.log"
"$forage" run "$suite" --out "$work/two" --only centralised/seed-0 > /dev/null 2>&1
check "run clears them" test -z "$(ls -A "$work/two/centralised" | grep tmp-)"

# A suite is a regular file with a table: not a FIFO (no hang), a device or an empty file.
mkfifo "$work/fifo.toml"
: > "$work/empty.toml"
printf '# only a comment\n' > "$work/comment.toml"
for f in "$work/fifo.toml" /dev/null "$work/empty.toml" "$work/comment.toml"; do
  timeout 60 "$forage" validate "$f" > "$work/bad-suite.log" 2>&1
  check "suite $f: exit 2" test $? -eq 2
  check "suite $f: says why" grep -q "is not a regular file\|holds no table" "$work/bad-suite.log"
done

# --max-memory: neither negative nor more than the machine has.
for bad in -5 99999999999999999999 100000000G; do
  "$forage" run "$suite" --out "$work/mem" --max-memory "$bad" > "$work/mem.log" 2>&1
  check "--max-memory $bad: exit 2" test $? -eq 2
  check "--max-memory $bad: nothing written" test ! -e "$work/mem"
done

# --set KEY=VALUE: a one-off change recorded in the run's config; a bad key or form is
# exit 2 with nothing written.
"$forage" run "$suite" --out "$work/set" --only marl/seed-0 --set env.allies=1 \
  --set env.move_order=sequential > "$work/set.log" 2>&1
check "--set: exit 0" test $? -eq 0
check "--set: recorded in config.toml" grep -q '^allies = 1$' "$work/set/marl/seed-0/config.toml"
check "--set: a bare word is a string" grep -q '^move_order = "sequential"$' "$work/set/marl/seed-0/config.toml"
"$forage" run "$suite" --out "$work/set" --only marl/seed-0 > "$work/set2.log" 2>&1
check "--set then without: another config, refused" grep -q "holds the results of another config" "$work/set2.log"
for bad in env.sise=3 noequals env.allies=x; do
  "$forage" run "$suite" --out "$work/setbad" --only marl/seed-0 --set "$bad" > "$work/setbad-$bad.log" 2>&1
  check "--set $bad: exit 2" test $? -eq 2
  check "--set $bad: nothing written" test ! -e "$work/setbad"
done
check "--set env.sise=3: names the key" grep -q "env.sise" "$work/setbad-env.sise=3.log"

# A run of the same config under the same --root is copied from whatever suite made it:
# here suite "twin-b" (another name, the same cells) after suite "tiny" ran.
sed 's/^name = "tiny"/name = "twin-b"/' "$suite" > "$work/twin-b.toml"
"$forage" run "$suite" --root "$work/shared" --only tiny/marl/seed-0 > /dev/null 2>&1
"$forage" run "$work/twin-b.toml" --root "$work/shared" --only twin-b/marl/seed-0 > "$work/twin-b.log" 2>&1
check "across suites: exit 0" test $? -eq 0
check "across suites: copied, not trained" grep -q "^copy twin-b/marl/seed-0: same config as tiny/marl/seed-0" "$work/twin-b.log"
check "across suites: the copy names its source" grep -q '"same_as": "tiny/marl/seed-0"' "$work/shared/twin-b/marl/seed-0/manifest.json"
rm -r "$work/shared/twin-b"
"$forage" run "$work/twin-b.toml" --root "$work/shared" --only twin-b/marl/seed-0 --numerics native > "$work/twin-n.log" 2>&1
check "across suites, other numerics: trained, not copied" grep -q "^done twin-b/marl/seed-0" "$work/twin-n.log"

# forage status on a regular file.
"$forage" status "$suite" > "$work/stfile" 2>&1
check "status of a file: exit 2" test $? -eq 2
mkdir -p "$work/nothing"
"$forage" status "$work/nothing" > "$work/stempty" 2>&1
check "status of an empty directory: exit 2" test $? -eq 2
check "status of an empty directory: says so" grep -q "holds no runs" "$work/stempty"

finish
