#!/usr/bin/env bash
# make test-sanitize: the test suite under AddressSanitizer and UndefinedBehaviorSanitizer.
# Configures its own build directory (build-sanitize, FORAGE_SANITIZE=ON, RelWithDebInfo),
# builds forage_tests_sim, forage_tests_learn and forage, and runs the ctest tests sim,
# learn, cli and resume against them (regression and plots are left out: the first
# re-runs the quick suite twice, the second runs no C++). Prints the build and run times
# and a closing line "N passed, M failed"; exits non-zero on any failure.
# Usage: sanitize.sh [BUILD_DIR]    (env: SANITIZE_JOBS, default 1: each LibTorch
#        translation unit takes a minute or more and about 1 GB to compile)
set -u
repo=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$repo/build-sanitize}
jobs=${SANITIZE_JOBS:-1}
tests=(sim learn cli resume)

# LibTorch, OpenBLAS and libgomp are shared libraries built without sanitizers: ASan
# checks our code and what it hands them (its malloc interposes on theirs too). No
# suppression and no relaxed option is needed: leak checking stays on (torch's static
# registries are still reachable at exit, which LeakSanitizer does not report) and ODR
# checking too (no instrumented global is linked twice). The stricter checks below cost
# little; halt_on_error makes the first report fail the test.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

start=$(date +%s)
mkdir -p "$build"
nice -n 10 cmake -S "$repo" -B "$build" -DFORAGE_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; echo "0 passed, 1 failed"; exit 1; }
if ! nice -n 10 cmake --build "$build" -j "$jobs" --target forage_tests_sim forage_tests_learn forage; then
  echo "== sanitize: build failed"
  echo "0 passed, 1 failed"
  exit 1
fi
built=$(date +%s)
echo "== sanitize: build took $((built - start)) s (-j $jobs)"

passed=0
failed=0
failures=()
for t in "${tests[@]}"; do
  t0=$(date +%s)
  if (cd "$build" && nice -n 10 ctest -R "^${t}\$" --output-on-failure --timeout 5400); then
    passed=$((passed + 1))
    echo "ok   $t under ASan+UBSan ($(($(date +%s) - t0)) s)"
  else
    failed=$((failed + 1))
    failures+=("$t")
    echo "FAIL $t under ASan+UBSan ($(($(date +%s) - t0)) s)"
  fi
done
end=$(date +%s)
echo "== sanitize: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
[ "$failed" -eq 0 ] || echo "== sanitize: failed: ${failures[*]}"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
