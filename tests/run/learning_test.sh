#!/bin/bash
# The golden check catches a learner that does not learn. The quick suite's learners learn
# (its record's trained teams win evaluation episodes), so with the TD target's sign flipped
# (FORAGE_FAULT=td-sign) and other bit-deciding facts (--numerics native, so that verify
# compares by its statistical rule rather than bit for bit), verify against the record must
# say "differs statistically" for every run; without the fault, the same runs pass.
# Usage: learning_test.sh FORAGE SOURCE_DIR
set -u
forage=$1
cd "$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); else echo "FAILED: $*"; fail=$((fail + 1)); fi; }
golden=tests/golden/quick
only=()
for cell in sharing-4x15 sharing-10x6 shared-dqn; do
  for seed in 0 1; do only+=(--only "$cell,lr=0.001/seed-$seed"); done
done

# The record learns: its trained teams win, in every one of these cells.
for cell in sharing-4x15 sharing-10x6 shared-dqn; do
  wins=$(cat "$golden/$cell,lr=0.001"/seed-*/manifest.json |
    sed -n 's/.*"eval_successes": *\([0-9]*\).*/\1/p' | awk '{ s += $1 } END { print s + 0 }')
  check [ "${wins:-0}" -ge 4 ]
done

FORAGE_FAULT=td-sign "$forage" run suites/quick.toml --out "$tmp/broken" --numerics native --jobs 2 \
  "${only[@]}" > "$tmp/broken.log" 2>&1
check grep -q "FORAGE_FAULT=td-sign: every DQN learner is broken on purpose" "$tmp/broken.log"
"$forage" verify "$golden" "$tmp/broken" > "$tmp/broken.out" 2>&1
rc=$?
check [ $rc -eq 1 ]
check grep -q "0 bit-identical, 0 agreed statistically, 6 differed" "$tmp/broken.out"
check [ "$(grep -c "differs statistically" "$tmp/broken.out")" -eq 6 ]
[ $fail -eq 0 ] || cat "$tmp/broken.out"

"$forage" run suites/quick.toml --out "$tmp/sound" --numerics native --jobs 2 "${only[@]}" > "$tmp/sound.log" 2>&1
"$forage" verify "$golden" "$tmp/sound" > "$tmp/sound.out" 2>&1
check [ $? -eq 0 ]
check grep -q " 0 differed" "$tmp/sound.out"

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
