#!/usr/bin/env bash
# forage eval: a run's saved networks (run.save_models) played again. With the run's seed
# and episodes it gives the run's eval.csv (and traces) byte for byte, for every approach;
# another seed gives other episodes; a run without models, a tampered model file and an
# --out directory forage eval did not write are refused with exit 1 and nothing written.
# run.save_models is output only: config_sha256 does not change, config.toml names it
# only when true, and a complete run without models is rerun for a cell that asks for them.
# Usage: eval_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"

"$forage" run "$repo/tests/data/eval.toml" --out "$work/runs" --jobs 2 > "$work/run.out" 2>&1
check "runs with save_models complete" test $? -eq 0 || cat "$work/run.out"

listed() {  # listed RUN_DIR: the file names its manifest lists, one a line
  python3 -c 'import json,sys; print("\n".join(json.load(open(sys.argv[1]))["files"]))' "$1/manifest.json"
}
models() { listed "$1" | grep '\.pt$' | tr '\n' ' '; }
check "sharing saves the leader and each ally" test "$(models "$work/runs/sharing/seed-0")" = "leader.pt ally-1.pt ally-2.pt "
check "marl saves every agent" test "$(models "$work/runs/marl/seed-0")" = "agent-0.pt agent-1.pt agent-2.pt "
check "centralised saves the central network" test "$(models "$work/runs/centralised/seed-0")" = "central.pt "
check "shared-dqn saves the shared network" test "$(models "$work/runs/shared-dqn/seed-0")" = "shared.pt "
check "config.toml names save_models when true" grep -q "^save_models = true$" "$work/runs/sharing/seed-0/config.toml"

# A model file deleted with its manifest entry: damaged, for status as for run.
mkdir -p "$work/nomodel/marl"
cp -r "$work/runs/marl/seed-0" "$work/nomodel/marl/seed-0"
rm "$work/nomodel/marl/seed-0/agent-2.pt"
python3 -c 'import json,sys; p=sys.argv[1]; m=json.load(open(p)); del m["files"]["agent-2.pt"]; json.dump(m, open(p, "w"), indent=2)' "$work/nomodel/marl/seed-0/manifest.json"
"$forage" status "$work/nomodel" > "$work/nomodel.out" 2>&1
check "model file and entry deleted: damaged" grep -q "^marl/seed-0 *damaged .*does not list agent-2.pt" "$work/nomodel.out"

# The run's seed and episodes (the defaults): the run's eval.csv and traces, every approach.
for cell in sharing marl centralised shared-dqn; do
  run=$work/runs/$cell/seed-0
  "$forage" eval "$run" --out "$work/ev/$cell" --trace 2 > "$work/ev-$cell.out" 2>&1
  check "$cell: eval exits 0" test $? -eq 0 || cat "$work/ev-$cell.out"
  check "$cell: eval.csv byte-identical to the run's" cmp "$run/eval.csv" "$work/ev/$cell/eval.csv"
  check "$cell: trace.csv byte-identical to the run's" cmp "$run/trace.csv" "$work/ev/$cell/trace.csv"
  check "$cell: resources.csv byte-identical" cmp "$run/resources.csv" "$work/ev/$cell/resources.csv"
done
run=$work/runs/sharing/seed-0
check "eval.json names the run's manifest sha256" grep -q "\"run_manifest_sha256\": \"$(sha256sum "$run/manifest.json" | cut -d' ' -f1)\"" "$work/ev/sharing/eval.json"
check "eval.json: seed and episodes" grep -q '"episodes": 4' "$work/ev/sharing/eval.json"
check "eval.json: the run's numerics" grep -q '"numerics": "portable"' "$work/ev/sharing/eval.json"

# torch::save gives the same bytes for the same networks: a second run of the same config
# in another process saves identical model files.
"$forage" run "$repo/tests/data/eval.toml" --out "$work/again" --only sharing/seed-0 > /dev/null 2>&1
check "model files byte-identical across runs" cmp "$run/leader.pt" "$work/again/sharing/seed-0/leader.pt"
check "ally model files byte-identical across runs" cmp "$run/ally-2.pt" "$work/again/sharing/seed-0/ally-2.pt"

# forage verify compares the model files where both sides have them.
"$forage" verify "$work/runs" "$work/again" --report "$work/verify" > "$work/verify.out" 2>&1
check "verify: the same networks agree" grep -q "1 bit-identical, 0 agreed statistically, 0 differed" "$work/verify.out"
cp "$work/again/sharing/seed-0/ally-1.pt" "$work/again/sharing/seed-0/leader.pt"
python3 - "$work/again/sharing/seed-0" <<'PY'
import hashlib, json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
data = open(os.path.join(d, "leader.pt"), "rb").read()
m["files"]["leader.pt"] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
json.dump(m, open(os.path.join(d, "manifest.json"), "w"), indent=2)
PY
"$forage" verify "$work/runs" "$work/again" --report "$work/verify2" > "$work/verify2.out" 2>&1
check "verify: other networks differ" test $? -eq 1
check "verify: names the model file" grep -q "leader.pt: the networks' bytes differ" "$work/verify2.md"

# A run made under --numerics native is evaluated under native (its manifest's numerics)
# unless --numerics says otherwise.
"$forage" run "$repo/tests/data/eval.toml" --out "$work/native" --only sharing/seed-0 --numerics native > "$work/native.out" 2>&1
check "native run: exit 0" test $? -eq 0 || cat "$work/native.out"
"$forage" eval "$work/native/sharing/seed-0" --out "$work/ev-native" > /dev/null 2>&1
check "native run: evaluated under native" grep -q '"numerics": "native"' "$work/ev-native/eval.json"
check "native run: its eval.csv" cmp "$work/native/sharing/seed-0/eval.csv" "$work/ev-native/eval.csv"
"$forage" eval "$work/native/sharing/seed-0" --out "$work/ev-native" --numerics portable > /dev/null 2>&1
check "--numerics portable overrides the run's" grep -q '"numerics": "portable"' "$work/ev-native/eval.json"

# Another seed: other worlds, another eval.csv; more episodes: more rows.
"$forage" eval "$run" --out "$work/seed7" --seed 7 --episodes 6 > /dev/null 2>&1
check "another seed: exit 0" test $? -eq 0
check "another seed: another eval.csv" test "$(cat "$run/eval.csv")" != "$(head -n 5 "$work/seed7/eval.csv")"
check "--episodes 6: six rows" test "$(wc -l < "$work/seed7/eval.csv")" -eq 7
check "another seed: recorded" grep -q '"seed": 7' "$work/seed7/eval.json"

# The evaluation worlds are prefix-stable: more episodes at the run's seed begin with the
# run's own (the confirmatory plan reads the paper's 50 of its 500 this way), every approach.
for cell in sharing marl centralised shared-dqn; do
  "$forage" eval "$work/runs/$cell/seed-0" --out "$work/prefix-$cell" --episodes 9 > /dev/null 2>&1
  check "$cell: 9 episodes begin with the run's 4" \
    test "$(cat "$work/runs/$cell/seed-0/eval.csv")" = "$(head -n 5 "$work/prefix-$cell/eval.csv")"
done

# Its own output is replaced; anything else is not.
"$forage" eval "$run" --out "$work/seed7" > /dev/null 2>&1
check "its own --out replaced: exit 0" test $? -eq 0
check "its own --out replaced: the run's eval.csv now" cmp "$run/eval.csv" "$work/seed7/eval.csv"
mkdir -p "$work/foreign"
echo "my notes" > "$work/foreign/notes.txt"
"$forage" eval "$run" --out "$work/foreign" > "$work/foreign.out" 2>&1
check "foreign --out: exit 1" test $? -eq 1
check "foreign --out: says why" grep -q "^forage: eval: .*foreign exists and holds no eval.json written by forage eval" "$work/foreign.out"
check "foreign --out: its file untouched" test "$(cat "$work/foreign/notes.txt")" = "my notes"
check "foreign --out: nothing written" test "$(ls -A "$work/foreign")" = "notes.txt"
check "foreign --out: no temporary directory left" test -z "$(ls -A "$work" | grep tmp)"

# A tampered model file: the run is damaged.
cp -r "$run" "$work/tampered"
printf 'X' | dd of="$work/tampered/leader.pt" bs=1 seek=2000 conv=notrunc 2> /dev/null
"$forage" eval "$work/tampered" --out "$work/ev-tampered" > "$work/tampered.out" 2>&1
check "tampered model: exit 1" test $? -eq 1
check "tampered model: names the file" grep -q "^forage: eval: .*tampered.*leader.pt: sha256 differs" "$work/tampered.out"
check "tampered model: nothing written" test ! -e "$work/ev-tampered"

# --out is replaced only when it holds nothing but what its eval.json lists: not the run
# itself with an eval.json put in it, not an output with a user's file added.
cp -r "$run" "$work/own"
cp "$work/ev/sharing/eval.json" "$work/own/"
"$forage" eval "$work/own" --out "$work/own" > "$work/own.out" 2>&1
check "--out the run itself: exit 1" test $? -eq 1
check "--out the run itself: says what it holds" grep -q "holds what its eval.json does not list (.*config.toml" "$work/own.out"
check "--out the run itself: kept" cmp "$run/train.csv" "$work/own/train.csv"
echo "mine" > "$work/ev/sharing/notes.txt"
"$forage" eval "$run" --out "$work/ev/sharing" > "$work/notes.out" 2>&1
check "--out with a user's file: exit 1" test $? -eq 1
check "--out with a user's file: kept" test "$(cat "$work/ev/sharing/notes.txt")" = "mine"
rm "$work/ev/sharing/notes.txt"
"$forage" eval "$run" --out "$work/ev/sharing" > "$work/again-out.out" 2>&1
check "--out of its own output: replaced" test $? -eq 0

# Not a run: exit 2.
"$forage" eval "$work/nowhere" --out "$work/ev-nowhere" > "$work/nowhere.out" 2>&1
check "no run: exit 2" test $? -eq 2
check "no run: says so" grep -q "^forage: eval: .*nowhere holds no forage run" "$work/nowhere.out"

# A run without models (run.save_models false, the default): refused, naming the run.
plain=$work/plain.toml
sed 's/^seeds = .*/seeds = [0]/' "$repo/tests/data/tiny.toml" > "$plain"
"$forage" run "$plain" --out "$work/plain" --only sharing/seed-0 > /dev/null 2>&1
prun=$work/plain/sharing/seed-0
check "default: config.toml does not name save_models" test -z "$(grep save_models "$prun/config.toml")"
check "default: the manifest's config does not name save_models" test -z "$(grep save_models "$prun/manifest.json")"
check "default: no model files" test -z "$(models "$prun")"
"$forage" eval "$prun" --out "$work/ev-plain" > "$work/plain.out" 2>&1
check "no models: exit 1" test $? -eq 1
check "no models: names the run and the key" grep -q "^forage: eval: $prun has no model files: the run was made without run.save_models = true" "$work/plain.out"
check "no models: nothing written" test ! -e "$work/ev-plain"

# The same suite asking for models: same config_sha256, the run is rerun (a run without
# models cannot serve it), and its eval.csv is the one it had.
sha_before=$(grep '"config_sha256"' "$prun/manifest.json")
cp "$prun/eval.csv" "$work/plain-eval.csv"
sed 's/^\[run\]$/[run]\nsave_models = true/' "$plain" > "$work/models.toml"
"$forage" status "$work/plain" "$work/models.toml" > "$work/st-models.out" 2>&1
check "asking for models: status agrees with run, not done" test $? -eq 1
check "asking for models: status says why" grep -q "^sharing/seed-0 *missing *no model files" "$work/st-models.out"
"$forage" run "$work/models.toml" --out "$work/plain" --only sharing/seed-0 > "$work/rerun.out" 2>&1
check "asking for models: rerun, said so" grep -q "^rerun sharing/seed-0: its results have no model files" "$work/rerun.out"
check "asking for models: model files now" test "$(models "$prun")" = "leader.pt ally-1.pt ally-2.pt "
check "save_models is outside config_sha256" test "$sha_before" = "$(grep '"config_sha256"' "$prun/manifest.json")"
check "save_models changes no result" cmp "$work/plain-eval.csv" "$prun/eval.csv"
"$forage" run "$work/models.toml" --out "$work/plain" --only sharing/seed-0 > "$work/skip.out" 2>&1
check "with models: complete, skipped" grep -q "^skip sharing/seed-0" "$work/skip.out"
# Two cells of one config, one asking for models: the other's results cannot serve it as
# a copy (the other way round they can).
cat > "$work/pair.toml" <<'TOML'
[env]
size = 12
radius = 3
steps = 10
allies = 1
adversaries = 1
[run]
lifetimes = 2
episodes_per_lifetime = 1
eval_episodes = 2
[dqn]
warmup = 5
batch_size = 4
[[sweep]]
"run.save_models" = [false, true, true]
name = ["plain", "models", "models-too"]
TOML
"$forage" run "$work/pair.toml" --out "$work/pair" --jobs 1 > "$work/pair.out" 2>&1
check "pair: exit 0" test $? -eq 0 || cat "$work/pair.out"
check "pair: the plain cell has no models" test -z "$(models "$work/pair/plain/seed-0")"
check "pair: the models cell has its models" test "$(models "$work/pair/models/seed-0")" = "leader.pt ally-1.pt "
check "pair: not a copy of the plain cell" test -z "$(grep "copy models/seed-0" "$work/pair.out")"
check "pair: a cell asking for models may copy one that has them" grep -q "^copy models-too/seed-0: same config as models/seed-0" "$work/pair.out"
check "pair: the copy has the models" cmp "$work/pair/models/seed-0/leader.pt" "$work/pair/models-too/seed-0/leader.pt"
finish
