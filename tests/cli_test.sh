#!/usr/bin/env bash
# The forage command line, as a user types it.
# Usage: bash tests/cli_test.sh <path-to-forage> <repo-dir>
# Prints one line per check and a closing line "N passed, M failed"; exits non-zero on
# any failure.
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <path-to-forage> <repo-dir>" >&2
  echo "0 passed, 1 failed"
  exit 2
fi
forage=$(realpath "$1")
repo=$2

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "ok   $1"; }
fail() {
  failed=$((failed + 1))
  echo "FAIL $1"
  if [ -n "${2:-}" ]; then printf '%s\n' "$2" | sed 's/^/       /'; fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}

if [ ! -x "$forage" ]; then
  fail "forage binary exists: $1"
  finish
fi
if ! cd "$repo"; then
  fail "repo directory exists: $repo"
  finish
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/forage-cli-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# run ARGS...: runs forage, sets rc, out and err.
run() {
  "$forage" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  rc=$?
  out=$(cat "$tmp/stdout")
  err=$(cat "$tmp/stderr")
}

# expect NAME CONDITION...: passes when the condition (a command) succeeds.
expect() {
  local name=$1
  shift
  if "$@"; then pass "$name"; else fail "$name" "rc=$rc
stdout: $out
stderr: $err"; fi
}
has() { [[ "$1" == *"$2"* ]]; }
differ() { ! cmp -s "$1" "$2"; }
has_line() { printf '%s\n' "$1" | grep -Eq "$2"; }

# --- version -----------------------------------------------------------------------------
run --version
expect "--version exits 0" test "$rc" -eq 0
expect "--version names libtorch" has_line "$out" '^libtorch [0-9]'
expect "--version names blas" has_line "$out" '^blas .+'
expect "--version names threads" has_line "$out" '^threads [0-9]+'

# --- simulate ----------------------------------------------------------------------------
# suites/quick.toml: 30x30, 50 steps, 1 leader + 4 allies + 5 adversaries = 10 agents, so
# 2 episodes give 1 header + 2 x (50 + 1) x 10 rows.
run simulate suites/quick.toml --episodes 2 --seed 3 --trace "$tmp/sim1"
expect "simulate quick.toml exits 0" test "$rc" -eq 0
for f in trace.csv resources.csv config.toml; do
  expect "simulate writes $f" test -s "$tmp/sim1/$f"
done
expect "trace.csv header" test "$(head -n 1 "$tmp/sim1/trace.csv" 2>/dev/null)" = \
  "episode,step,agent,role,x,y,action,collected,r_c,r_e,r_a,reward"
expect "trace.csv has 1021 lines" test "$(wc -l <"$tmp/sim1/trace.csv" 2>/dev/null)" -eq 1021
expect "resources.csv header" test "$(head -n 1 "$tmp/sim1/resources.csv" 2>/dev/null)" = "episode,x,y"
expect "config.toml records the seed" grep -q '^seeds = \[3\]$' "$tmp/sim1/config.toml"
run validate "$tmp/sim1/config.toml"
expect "config.toml is itself a valid suite" test "$rc" -eq 0

run simulate suites/quick.toml --episodes 2 --seed 3 --trace "$tmp/sim2"
expect "simulate twice exits 0" test "$rc" -eq 0
for f in trace.csv resources.csv config.toml; do
  expect "same seed gives an identical $f" cmp -s "$tmp/sim1/$f" "$tmp/sim2/$f"
done
run simulate suites/quick.toml --episodes 2 --seed 4 --trace "$tmp/sim3"
expect "another seed gives another trace" differ "$tmp/sim1/trace.csv" "$tmp/sim3/trace.csv"

run simulate suites/quick.toml --episodes 0 --trace "$tmp/sim0"
expect "--episodes 0 is refused" test "$rc" -ne 0
expect "--episodes 0 writes nothing" test ! -e "$tmp/sim0"
expect "--episodes 0 names a short range" has "$err" "not in range 1 to 1000000"

# --trace into a directory of other files (a run's): refused, nothing replaced; into its
# own output again: replaced.
mkdir -p "$tmp/arun"
echo "the run's" > "$tmp/arun/config.toml"
echo "{}" > "$tmp/arun/manifest.json"
run simulate suites/quick.toml --trace "$tmp/arun"
expect "--trace into a run: exit 2" test "$rc" -eq 2
expect "--trace into a run: says what it holds" has "$err" "holds what forage simulate does not write (manifest.json)"
expect "--trace into a run: its config.toml kept" test "$(cat "$tmp/arun/config.toml")" = "the run's"
run simulate suites/quick.toml --episodes 2 --seed 3 --trace "$tmp/sim2"
expect "--trace into its own output: exit 0" test "$rc" -eq 0

run simulate suites/quick.toml --team-policy nonsense --trace "$tmp/simp"
expect "an unknown --team-policy is refused" test "$rc" -ne 0
expect "an unknown --team-policy writes nothing" test ! -e "$tmp/simp"

touch "$tmp/a-file"
run simulate suites/quick.toml --trace "$tmp/a-file/sub"
expect "an unwritable --trace fails" test "$rc" -ne 0
expect "an unwritable --trace is named" has "$err" "$tmp/a-file/sub"

# --- bad suites --------------------------------------------------------------------------
# file | where (line:col) | key | hint
bad_suites=(
  "unknown_key.toml|3:1|env.sise|did you mean 'size'"
  "misspelt_table.toml|1:2|enviroment|did you mean [env]"
  "wrong_table.toml|3:1|env.learning_rate|belongs in [dqn]"
  "wrong_type.toml|2:8|env.size|expected integer, got a string"
  "float_for_int.toml|2:9|env.steps|expected integer, got a float"
  "out_of_range.toml|3:11|env.density|out of range"
  "empty_seeds.toml|2:9|run.seeds|must not be empty"
  "duplicate_seed.toml|2:9|run.seeds|lists a seed twice"
  "bad_choice.toml|2:12|run.approach|must be one of sharing|marl|centralised"
  "syntax_error.toml|3:||TOML syntax error"
  "top_level_key.toml|1:1|size|belongs in [env]"
  "cell_name_path.toml|4:18|sweep.name|cell name '..' cannot name a results directory"
  "cell_name_seed.toml|4:18|sweep.name|cell name 'seed-0' must not have the form seed-<k>"
  "sweep_key_twice.toml|5:1|sweep.env.size|in two [[sweep]] tables"
  "key_twice_in_a_sweep.toml|3:||a key or table defined twice"
  "cell_name_too_long.toml|4:9|sweep.name|is 300 bytes; a results directory name is at most 255 bytes"
  "too_many_runs.toml|3:9|run.seeds|200000 runs; a suite expands to at most 100000 runs"
  "int_beyond_range.toml|3:9|env.steps|must be 1 to 100000000"
)
for entry in "${bad_suites[@]}"; do
  IFS='|' read -r file where key hint <<<"$entry"
  path=tests/data/bad/$file
  dir="$tmp/bad-${file%.toml}"
  run simulate "$path" --episodes 1 --trace "$dir"
  expect "$file: simulate fails" test "$rc" -ne 0
  expect "$file: message names $path:$where" has "$err" "$path:$where"
  if [ -n "$key" ]; then expect "$file: message names $key" has "$err" " $key: "; fi
  expect "$file: message says '$hint'" has "$err" "$hint"
  expect "$file: nothing written" test ! -e "$dir"
done
# validate takes many files (one call: each forage start loads LibTorch, about a second).
bad_paths=()
for entry in "${bad_suites[@]}"; do bad_paths+=("tests/data/bad/${entry%%|*}"); done
run validate "${bad_paths[@]}"
expect "validate of the bad suites: exit 2 (bad input)" test "$rc" -eq 2
expect "validate of the bad suites prints no ok" test -z "$out"
for entry in "${bad_suites[@]}"; do
  IFS='|' read -r file where key hint <<<"$entry"
  expect "$file: validate names tests/data/bad/$file:$where" has "$err" "tests/data/bad/$file:$where"
done

# --- validate ----------------------------------------------------------------------------
run validate suites/quick.toml
expect "validate quick.toml exits 0" test "$rc" -eq 0
expect "validate quick.toml says ok" has "$out" "suites/quick.toml: ok"

run validate suites/quick.toml tests/data/bad/unknown_key.toml
expect "validate good + bad fails" test "$rc" -ne 0
expect "validate good + bad still reports the good one" has "$out" "suites/quick.toml: ok"
expect "validate good + bad names the bad one" has "$err" "tests/data/bad/unknown_key.toml:3:1"

# --- missing file, directory -------------------------------------------------------------
run simulate "$tmp/none.toml" --trace "$tmp/out-missing"
expect "missing suite: simulate fails" test "$rc" -ne 0
expect "missing suite: message names the file" has "$err" "$tmp/none.toml: no such file"
expect "missing suite: nothing written" test ! -e "$tmp/out-missing"
run validate "$tmp/none.toml"
expect "missing suite: validate fails" test "$rc" -ne 0
expect "missing suite: validate names the file" has "$err" "$tmp/none.toml: no such file"

run simulate tests/data --trace "$tmp/out-dir"
expect "directory as suite: simulate fails" test "$rc" -ne 0
expect "directory as suite: message says so" has "$err" "tests/data: is a directory"
expect "directory as suite: nothing written" test ! -e "$tmp/out-dir"
run validate tests/data
expect "directory as suite: validate fails" test "$rc" -ne 0
expect "directory as suite: validate says so" has "$err" "tests/data: is a directory"

# --- params ------------------------------------------------------------------------------
run params
expect "params exits 0" test "$rc" -eq 0
expect "params lists env.size" has "$out" '`env.size`'
expect "params lists run.seeds" has "$out" '`run.seeds`'

# --- list --csv ----------------------------------------------------------------------------
# One row per cell; cell names hold commas, so they are quoted; the floor is its parts'
# sum, and the expected seconds are the ones of the plain listing (from the calibration
# file: a probe measures anew each time).
run list --csv --no-probe suites/paper/sharing.toml
expect "list --csv exits 0" test "$rc" -eq 0
expect "list --csv header" has_line "$out" '^suite,cell,approach,runs,estimated_s,peak_bytes,train_s,eval_s,expected_s$'
expect "list --csv quotes a cell name with commas" \
  has_line "$out" '^"sharing","lifetimes=10,episodes_per_lifetime=40",sharing,5,[0-9]+\.[0-9]{3},[0-9]+,[0-9]+\.[0-9]{3},[0-9]+\.[0-9]{3},[0-9]+\.[0-9]{3}$'
expect "list --csv has one row per cell" test "$(printf '%s\n' "$out" | wc -l)" -eq 7
row=$(printf '%s\n' "$out" | grep 'lifetimes=2,' | sed 's/^"[^"]*","[^"]*",//')
expect "list --csv: the floor is training plus evaluation" \
  awk -F, -v r="$row" 'BEGIN { split(r, f, ","); d = f[3] - f[5] - f[6]; exit !(d > -0.01 && d < 0.01) }'
csv_est=$(printf '%s\n' "$row" | awk -F, '{ printf "%d", $7 }')
run list --no-probe suites/paper/sharing.toml
plain_est=$(printf '%s\n' "$out" | grep 'lifetimes=2,' | sed 's/.*~\([0-9]*\) s, ~.* each/\1/')
expect "list shows each run's memory" has_line "$out" 'lifetimes=2,.*~[0-9]+ MB each$'
expect "list --csv agrees with list" test "$(( csv_est - plain_est ))" -ge -1 -a "$(( csv_est - plain_est ))" -le 1
expect "list --no-probe names its calibration" has "$out" "bench/calibration.json ("
run list suites/quick.toml
expect "list measures by default" has "$out" "measured now: a few steps of each of 4 distinct network(s)"
probed=$(printf '%s\n' "$out" | grep 'marl,lr=0.001 ' | sed 's/.*~\([0-9]*\) s, ~.* each/\1/')
expect "list: a probed estimate is a positive number of seconds" test "${probed:-0}" -ge 1
run list --csv tests/data/bad/unknown_key.toml
expect "list --csv of a bad suite fails" test "$rc" -ne 0

# --- run --only ----------------------------------------------------------------------------
# One id per --only, whole (cell names hold commas); an id that names no run is an error.
cat > "$tmp/only.toml" <<'TOML'
[env]
size = 12
radius = 3
steps = 10
allies = 1
adversaries = 1
[run]
lifetimes = 2
episodes_per_lifetime = 1
eval_episodes = 1
seeds = [0, 1]
[dqn]
warmup = 4
batch_size = 2
replay_capacity = 50
[[sweep]]
"reward.w_ally" = [0.25, 0.5]
"reward.w_adversary" = [0.5, 0.75]
TOML
cell1='w_ally=0.25,w_adversary=0.5'
cell2='w_ally=0.5,w_adversary=0.75'
run run --only "$cell1/seed-1" --only "$cell2/seed-0" "$tmp/only.toml" --out "$tmp/only-out"
expect "run --only twice exits 0" test "$rc" -eq 0
expect "run --only: the first id ran" test -s "$tmp/only-out/$cell1/seed-1/manifest.json"
expect "run --only: the second id ran" test -s "$tmp/only-out/$cell2/seed-0/manifest.json"
expect "run --only: nothing else ran" test "$(find "$tmp/only-out" -name manifest.json | wc -l)" -eq 2
expect "progress off a terminal: a line per finished run with k/N, wins, elapsed, ETA" \
  test "$(printf '%s\n' "$err" | grep -cE '^done .+/seed-[01] \([12]/2, [01]/1 evaluation wins, elapsed [0-9hms]+, ETA [0-9hms]+\)$')" -eq 2
expect "progress off a terminal: no carriage returns" test "$(printf '%s' "$err" | tr -cd '\r' | wc -c)" -eq 0
run run "$tmp/only.toml" --out "$tmp/only-bad" --only "$cell1/seed-7"
expect "run --only unknown id fails" test "$rc" -ne 0
expect "run --only unknown id is named" has "$err" "--only $cell1/seed-7: no such run"
expect "run --only unknown id: nothing written" test ! -e "$tmp/only-bad"

# --- usage and exit codes (0 ok, 1 a run or check failed, 2 bad input or usage) ----------
run
expect "no subcommand: exit 2" test "$rc" -eq 2
expect "no subcommand: says so" has "$err" "forage: no subcommand given"
expect "no subcommand: usage on stderr" has "$err" "Subcommands:"
expect "no subcommand: nothing on stdout" test -z "$out"
run frobnicate
expect "unknown subcommand: exit 2" test "$rc" -eq 2
expect "unknown subcommand: message prefixed forage:" has_line "$err" '^forage: '
run run suites/quick.toml --jobs 0 --out "$tmp/never"
expect "bad option value: exit 2" test "$rc" -eq 2
expect "bad option value: message prefixed forage:" has_line "$err" '^forage: .*jobs'
run -V
expect "-V is --version" has_line "$out" '^libtorch [0-9]'
run run --help
expect "help shows the default of --jobs" has_line "$out" 'jobs .*=2$'
expect "help has -j and -o" has "$out" "-j,--jobs"

# --- simulate: the cell of a suite with several ---------------------------------------------
# quick.toml's cells differ only in learning: one world, played without --cell, said so.
run simulate suites/quick.toml --trace "$tmp/sim-one-world"
expect "simulate of cells that share a world: exit 0" test "$rc" -eq 0
expect "simulate says which cell's config.toml it wrote" has "$err" "play one world; config.toml is cell sharing-2x30,lr=0.001's"
cat > "$tmp/worlds.toml" <<'TOML'
[env]
radius = 3
steps = 5
[[sweep]]
"env.size" = [20, 30]
TOML
run simulate "$tmp/worlds.toml" --trace "$tmp/sim-many"
expect "simulate of cells with different worlds, no --cell: exit 2" test "$rc" -eq 2
expect "simulate without --cell names the cells" has "$err" "its cells are: size=20, size=30"
expect "simulate without --cell: nothing written" test ! -e "$tmp/sim-many"
run simulate "$tmp/worlds.toml" --cell "no-such-cell" --trace "$tmp/sim-none"
expect "simulate --cell unknown: exit 2" test "$rc" -eq 2
expect "simulate --cell unknown is named" has "$err" "no cell named 'no-such-cell'"
run simulate "$tmp/worlds.toml" --cell "size=30" --trace "$tmp/sim-30"
expect "simulate --cell: exit 0" test "$rc" -eq 0
expect "simulate --cell: that cell's world" grep -q '^size = 30$' "$tmp/sim-30/config.toml"

# --- list: the wall time from --jobs, the rates from a bench baseline ------------------------
run list --no-probe suites/paper/sharing.toml --jobs 1 --baseline bench/baseline.json
expect "list --jobs 1 says so" has "$out" "with --jobs 1"
expect "list names where its rates come from" has "$out" "rates: bench/baseline.json (update"
one=$(printf '%s\n' "$out" | sed -n 's/.*(\([0-9.]*\) min with --jobs 1.*/\1/p')
run list --no-probe suites/paper/sharing.toml --jobs 2 --baseline bench/baseline.json
two=$(printf '%s\n' "$out" | sed -n 's/.*(\([0-9.]*\) min with --jobs 2.*/\1/p')
expect "list: two jobs take half the wall time" awk -v a="$one" -v b="$two" 'BEGIN { exit !(a > 0 && (a / b) > 1.9 && (a / b) < 2.1) }'
printf '{"benchmarks": [{"name": "BM_Update_median", "cpu_time": 1.0, "time_unit": "ms"}, {"name": "BM_Forward1_median", "cpu_time": 10.0, "time_unit": "us"}, {"name": "BM_EnvStep_median", "cpu_time": 1.0, "time_unit": "us"}]}' > "$tmp/fast.json"
run list --csv suites/paper/sharing.toml --baseline "$tmp/fast.json"
fast=$(printf '%s\n' "$out" | grep 'lifetimes=2,' | cut -d, -f6 | cut -d. -f1)
run list --csv suites/paper/sharing.toml --baseline bench/baseline.json
slow=$(printf '%s\n' "$out" | grep 'lifetimes=2,' | cut -d, -f6 | cut -d. -f1)
expect "list: a faster baseline gives a smaller estimate" test "$fast" -lt "$slow"
run list suites/paper/sharing.toml --baseline "$tmp/none.json"
expect "list --baseline missing: exit 2" test "$rc" -eq 2
printf '{"benchmarks": []}' > "$tmp/empty.json"
run list suites/paper/sharing.toml --baseline "$tmp/empty.json"
expect "list --baseline without the benchmarks: exit 2, named" has "$err" "no benchmark BM_Update"
printf '{"benchmarks": [{"name": "BM_Update", "cpu_time": 1e999}]}' > "$tmp/huge.json"
run list suites/paper/sharing.toml --baseline "$tmp/huge.json"
expect "list --baseline with a number past double: exit 2, named" test "$rc" -eq 2 -a -n "$(printf '%s' "$err" | grep 'huge.json: not valid JSON')"
run list suites/paper/sharing.toml --seeds 0
expect "list --seeds 0 counts one run a cell" has_line "$out" 'lifetimes=10,episodes_per_lifetime=40 +sharing +1 run'

finish
