#!/usr/bin/env bash
# CI regression checks (make ci, and part of make test): determinism and the golden results.
#  1. The quick suite run with --jobs 2 and again with --jobs 1 gives byte-identical
#     result files, timing apart (forage verify: the first differing file and line).
#  2. That run verifies against the committed golden set tests/golden/quick, the quick
#     suite's record, with the rule of `make reproduce`: byte-identical where the
#     bit-deciding facts match (every AVX2 machine with the Debian stack under
#     --numerics portable), else within the statistical rule the report states.
# Usage: regression.sh FORAGE [PYTHON]
set -u
forage=$1
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$repo"
passed=0
failed=0

"$forage" run suites/quick.toml --out "$work/jobs2" --jobs 2 2>"$work/jobs2.log" || { cat "$work/jobs2.log"; exit 1; }
"$forage" run suites/quick.toml --out "$work/jobs1" --jobs 1 2>"$work/jobs1.log" || { cat "$work/jobs1.log"; exit 1; }
"$forage" verify "$work/jobs2" "$work/jobs1" --report "$work/jobs" > "$work/jobs.out"
rc=$?
if [ $rc -eq 0 ] && grep -q " bit-identical, 0 agreed statistically, 0 differed" "$work/jobs.out"; then
  passed=$((passed + 1))
else
  cat "$work/jobs.out"
  echo "FAIL: --jobs 2 and --jobs 1 differ"
  failed=$((failed + 1))
fi

golden=tests/golden/quick
if [ ! -d "$golden" ]; then
  echo "FAIL: no golden set at $golden (make golden)"
  failed=$((failed + 1))
else
  "$forage" verify "$golden" "$work/jobs2" --report "$work/golden" > "$work/golden.out"
  rc=$?
  cat "$work/golden.out"
  if [ $rc -eq 0 ]; then
    passed=$((passed + 1))
  else
    echo "FAIL: results differ from the golden set (if deliberate: make golden, and say why in the commit)"
    sed -n '/## Machine facts/,/## Rule/p' "$work/golden.md"
    failed=$((failed + 1))
  fi
fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
