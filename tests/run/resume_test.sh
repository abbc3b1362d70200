#!/usr/bin/env bash
# Resume after a crash: a run killed with SIGKILL at several moments leaves no file that
# could be taken for a result, and the next `forage run` finishes the rest, with results
# identical (timing columns apart) to an uninterrupted run.
# Usage: resume_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
suite=$repo/tests/data/tiny.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL: $*"; failed=$((failed + 1)); }

# Every result directory is either complete (manifest last, all files) or absent.
check_no_partial() {
  local root=$1 label=$2
  for d in "$root"/*/seed-*; do
    [ -d "$d" ] || continue
    for f in manifest.json train.csv eval.csv rewards.csv roles.csv timing.csv cost.csv config.toml; do
      [ -f "$d/$f" ] || { bad "$label: $d has no $f"; return; }
    done
    grep -q '"status": "complete"' "$d/manifest.json" || { bad "$label: $d incomplete"; return; }
  done
  ok
}

"$forage" run "$suite" --out "$work/ref" --jobs 2 >/dev/null 2>&1 || bad "reference run failed"

for delay in 0.3 1 2 3; do
  out=$work/killed-$delay
  "$forage" run "$suite" --out "$out" --jobs 2 >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  check_no_partial "$out" "killed after ${delay}s"
  "$forage" run "$suite" --out "$out" --jobs 2 > "$work/resume.log" 2>&1 || bad "resume after ${delay}s failed"
  n=$(ls -d "$out"/*/seed-* 2>/dev/null | wc -l)
  [ "$n" -eq 9 ] && ok || bad "after resume ${delay}s: $n of 9 runs"
  ls -a "$out"/*/ | grep -q '\.tmp-' && bad "leftover temporary directory after resume" || ok
  # Every file, timing columns apart (forage verify: same facts, so bit for bit).
  if "$forage" verify "$work/ref" "$out" --report "$work/verify" | grep -q " bit-identical, 0 agreed statistically, 0 differed"; then
    ok
  else
    bad "after kill at ${delay}s, results differ from the uninterrupted run"
  fi
done

# A second run over complete results does nothing.
"$forage" run "$suite" --out "$work/ref" --jobs 2 > "$work/again.log" 2>&1
[ "$(grep -c '^skip' "$work/again.log")" -eq 9 ] && ok || bad "complete runs were not skipped"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
