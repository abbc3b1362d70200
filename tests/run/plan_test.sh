#!/usr/bin/env bash
# run.plan, the analysis plan a suite's runs answer to:
#  - no plan: the manifest has neither plan nor plan_sha256;
#  - a plan, relative to the suite file's directory: every run's manifest records it as
#    written and plan_sha256 is sha256sum of the file; config_sha256 and config.toml are
#    those of the same run without a plan;
#  - a missing plan file, or a directory: exit 2 naming file:line:col and run.plan, nothing
#    written;
#  - a resume after the plan changed (or was dropped) is refused, exit 2, naming the run
#    directory and both hashes, and the complete runs are left as they are;
#  - forage status and forage verify read planned runs; verify's facts name the plan;
#  - copies: from a run of the same plan, with the copy's own plan keys; never from a run
#    of another plan.
# Usage: plan_test.sh FORAGE REPO_DIR
set -u
forage=$(realpath "$1")
repo=$2
. "$repo/tests/support/testlib.sh"
cd "$work"

# suite FILE NAME [PLAN]: a tiny suite (two seeds, seconds) named NAME, with run.plan PLAN.
suite() {
  mkdir -p "$(dirname "$1")"
  cat > "$1" <<EOF
[suite]
name = "$2"

[env]
size = 14
radius = 3
steps = 20
allies = 2
adversaries = 3

[run]
lifetimes = 2
episodes_per_lifetime = 1
eval_episodes = 2
seeds = [0, 1]
${3:+plan = \"$3\"}

[dqn]
warmup = 10
batch_size = 8
replay_capacity = 200
EOF
}
key() { sed -n "s/^  \"$2\": \"\(.*\)\",\$/\1/p" "$1/manifest.json"; }  # key RUN_DIR KEY
sums() { (cd "$1" && find . -type f | sort | xargs sha256sum); }           # every file's sha256

# No plan.
suite bare.toml study
"$forage" run bare.toml --out bare > bare.log 2>&1
check "no plan: exit 0" test $? -eq 0
check "no plan: no plan key" bash -c '! grep -q "\"plan" bare/default/seed-0/manifest.json'

# A plan beside the suite file, run from another directory.
suite study/suite.toml study plan.toml
printf 'alpha = 0.05\n# the confirmatory contrasts\n' > study/plan.toml
want=$(sha256sum study/plan.toml | cut -d' ' -f1)
"$forage" run study/suite.toml --out res > run.log 2>&1
check "plan: exit 0" test $? -eq 0
for seed in 0 1; do
  d=res/default/seed-$seed
  check "plan: seed $seed records plan_sha256 = sha256sum of the file" test "$(key "$d" plan_sha256)" = "$want"
  check "plan: seed $seed records the plan as written" test "$(key "$d" plan)" = plan.toml
  check "plan: seed $seed config_sha256 as without a plan" \
    test "$(key "$d" config_sha256)" = "$(key "bare/default/seed-$seed" config_sha256)"
  check "plan: seed $seed config.toml as without a plan" cmp -s "$d/config.toml" "bare/default/seed-$seed/config.toml"
done

# Resume with the plan unchanged: skipped.
"$forage" run study/suite.toml --out res > again.log 2>&1
check "same plan: exit 0" test $? -eq 0
check "same plan: both runs skipped" test "$(grep -c '^skip' again.log)" -eq 2

# Resume after the plan changed, or with the plan dropped: refused, the runs left alone.
sums res > before.sums
cp study/plan.toml plan.orig
echo 'beta = 1' >> study/plan.toml
now=$(sha256sum study/plan.toml | cut -d' ' -f1)
"$forage" run study/suite.toml --out res > changed.log 2>&1
check "changed plan: exit 2" test $? -eq 2
check "changed plan: names the run directory and both hashes" \
  grep -q "res/default/seed-0 holds complete results made under the analysis plan with sha256 $want, but suite study/suite.toml names the plan study/plan.toml, whose sha256 is now $now" changed.log
check "changed plan: nothing skipped" bash -c '! grep -q "^skip" changed.log'
sums res > after.sums
check "changed plan: the runs left as they were" cmp -s before.sums after.sums
suite study/noplan.toml study
"$forage" run study/noplan.toml --out res > dropped.log 2>&1
check "dropped plan: exit 2" test $? -eq 2
check "dropped plan: names the hash and that the suite names none" \
  grep -q "res/default/seed-1 holds complete results made under the analysis plan with sha256 $want, but suite study/noplan.toml names no analysis plan" dropped.log
"$forage" run study/suite.toml --out bare > added.log 2>&1
check "plan added over runs made without: exit 2" test $? -eq 2
check "plan added over runs made without: says so" grep -q "bare/default/seed-0 holds complete results made under no analysis plan" added.log
sums res > after.sums
check "refusals: the runs left as they were" cmp -s before.sums after.sums
cp plan.orig study/plan.toml
"$forage" run study/suite.toml --out res > restored.log 2>&1
check "plan restored: skipped again" test "$(grep -c '^skip' restored.log)" -eq 2

# A missing plan file, and a directory.
suite study/missing.toml study no-such-plan.toml
"$forage" run study/missing.toml --out missing > missing.log 2>&1
check "missing plan: exit 2" test $? -eq 2
check "missing plan: names file:line:col and the key" grep -q "^forage: study/missing.toml:16:8: run.plan: " missing.log
check "missing plan: names the file" grep -q "'study/no-such-plan.toml' does not exist" missing.log
check "missing plan: nothing written" test ! -e missing
suite study/dir.toml study ..
"$forage" run study/dir.toml --out dir > dir.log 2>&1
check "plan is a directory: exit 2" test $? -eq 2
check "plan is a directory: says so" grep -q "study/dir.toml:16:8: run.plan: .* is a directory" dir.log
check "plan is a directory: nothing written" test ! -e dir

# forage status and verify on planned runs.
"$forage" status res study/suite.toml > status.log 2>&1
check "status: exit 0" test $? -eq 0
check "status: both runs done" test "$(grep -c '^default/seed-[01] *done' status.log)" -eq 2
"$forage" verify bare res --report verify > verify.log 2>&1
check "verify without against with a plan: bit-identical" grep -q " 2 bit-identical, 0 agreed statistically, 0 differed" verify.log
check "verify: the facts name the plan" grep -q "plan_sha256=$want" verify.md

# Copies: a second suite of the same plan gets copies with its plan keys; a suite of no
# plan does not copy from planned runs.
suite study/twin.toml twin plan.toml
suite study/other.toml other
"$forage" run study/suite.toml study/twin.toml --root root > copies.log 2>&1
check "copies: exit 0" test $? -eq 0
check "copies: the twin suite is copied" test "$(grep -c '^copy twin/' copies.log)" -eq 2
check "copies: a copy records the plan" test "$(key root/twin/default/seed-0 plan_sha256)" = "$want"
check "copies: and names its source" test "$(key root/twin/default/seed-0 same_as)" = study/default/seed-0
"$forage" run study/suite.toml study/other.toml --root root > other.log 2>&1
check "other plan: exit 0" test $? -eq 0
check "other plan: not copied from planned runs" bash -c '! grep -q "^copy other/" other.log'
check "other plan: runs without plan keys" bash -c '! grep -q "\"plan" root/other/default/seed-0/manifest.json'

finish
