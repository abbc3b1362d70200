#!/usr/bin/env bash
# CI regression checks (make ci): determinism and the golden results.
#  1. The quick suite run with --jobs 2 and again with --jobs 1 gives byte-identical
#     result files, timing columns apart; the first differing file and line is printed.
#  2. That run matches the committed golden set tests/golden/quick exactly when the BLAS
#     build, thread count and OpenBLAS kernel match the golden's manifests; otherwise it
#     says so and compares evaluation means within a stated tolerance.
# Usage: regression.sh FORAGE [PYTHON]
set -u
forage=$1
python=${2:-/usr/bin/python3}
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$repo"
passed=0
failed=0

"$forage" run suites/quick.toml --out "$work/jobs2" --jobs 2 2>"$work/jobs2.log" || { cat "$work/jobs2.log"; exit 1; }
"$forage" run suites/quick.toml --out "$work/jobs1" --jobs 1 2>"$work/jobs1.log" || { cat "$work/jobs1.log"; exit 1; }
if "$python" ci/compare_results.py "$work/jobs2" "$work/jobs1"; then
  passed=$((passed + 1))
else
  echo "FAIL: --jobs 2 and --jobs 1 differ"
  failed=$((failed + 1))
fi

golden=tests/golden/quick
machine() {  # the manifest lines that decide bit-identity
  grep -h -E '"(blas|blas_core|threads|openblas_coretype|torch_version)"' "$1" | sort -u
}
if [ ! -d "$golden" ]; then
  echo "FAIL: no golden set at $golden (make golden)"
  failed=$((failed + 1))
else
  ref=$(ls "$golden"/*/seed-*/manifest.json | head -n 1)
  now=$(ls "$work"/jobs2/*/seed-*/manifest.json | head -n 1)
  if [ "$(machine "$ref")" = "$(machine "$now")" ]; then
    if "$python" ci/compare_results.py "$golden" "$work/jobs2"; then
      passed=$((passed + 1))
    else
      echo "FAIL: results differ from the golden set (if deliberate: make golden, and say why in the commit)"
      failed=$((failed + 1))
    fi
  else
    echo "NOTE: this machine's BLAS/threads/kernel differ from the golden set's, so bit-identity"
    echo "      is not expected; comparing evaluation means within 50% instead."
    echo "golden:"; machine "$ref" | sed 's/^/  /'
    echo "here:"; machine "$now" | sed 's/^/  /'
    if "$python" ci/compare_results.py "$golden" "$work/jobs2" --summary-tolerance 0.5; then
      passed=$((passed + 1))
    else
      failed=$((failed + 1))
    fi
  fi
fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
