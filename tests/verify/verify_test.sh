#!/usr/bin/env bash
# forage verify against the quick suite's record (tests/golden/quick), as a user meets it:
# a faithful copy verifies bit for bit (exit 0); a changed number is named by file and
# line (exit 1), whether the manifest's checksums were updated too or not; a claim whose
# verdict changed fails; bad input exits 2; results of other numerics are judged by the
# stated statistical rule.
# Usage: verify_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"
cd "$repo"
golden=tests/golden/quick
run=marl,lr=0.001/seed-0
runs=$(find "$golden" -name manifest.json | wc -l)        # the record's runs and cells
cells=$(find "$golden" -mindepth 1 -maxdepth 1 -type d | wc -l)
verify() {  # verify NAME REF NEW: output in $work/NAME.out, exit code in rc
  "$forage" verify "$2" "$3" --report "$work/$1" > "$work/$1.out" 2>&1
  rc=$?
}

# A faithful copy.
cp -r "$golden" "$work/copy"
verify copy "$golden" "$work/copy"
check "copy: exit 0" test $rc -eq 0
check "copy: every run bit-identical" grep -q " $runs bit-identical, 0 agreed statistically, 0 differed" "$work/copy.out"
check "copy: claims compared and reproduced" grep -q "every claim's verdict reproduced" "$work/copy.out"
check "copy: report .md" grep -q "^# Verification" "$work/copy.md"
check "copy: report .csv, a row per run" test "$(grep -c "bit-identical" "$work/copy.csv")" -eq "$runs"
check "copy: the record untouched" test ! -e "$golden/verification.md"

# One number changed in one file: damaged (its checksum), and the line named.
cp -r "$golden" "$work/edited"
sed -i '3s/^\([0-9]*\),\([0-9]*\),/\1,9\2,/' "$work/edited/$run/eval.csv"
verify edited "$golden" "$work/edited"
check "edited: exit 1" test $rc -eq 1
check "edited: names the run and file" grep -q "$run: differs: damaged: .*eval.csv" "$work/edited.out"
check "edited: names the line" grep -q "eval.csv line 3" "$work/edited.out"

# The same change with the manifest's size and sha256 made to match: a clean run that
# differs from the record although every bit-deciding fact is the same.
cp -r "$golden" "$work/forged"
sed -i '3s/^\([0-9]*\),\([0-9]*\),/\1,9\2,/' "$work/forged/$run/eval.csv"
/usr/bin/python3 - "$work/forged/$run" <<'PY'
import hashlib, json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
data = open(os.path.join(d, "eval.csv"), "rb").read()
m["files"]["eval.csv"] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
json.dump(m, open(os.path.join(d, "manifest.json"), "w"), indent=2)
PY
verify forged "$golden" "$work/forged"
check "forged: exit 1" test $rc -eq 1
check "forged: same facts, different results, file and line" \
  grep -q "$run: differs: same bit-deciding facts, different results: eval.csv line 3" "$work/forged.out"
check "forged: names the column that differs" \
  grep -q "eval.csv line 3, column team_resources: reference" "$work/forged.out"

# A claim's verdict changed in the new results' report.
cp -r "$golden" "$work/claim"
/usr/bin/python3 - "$work/claim/claims.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
for r in rows:
    if r["id"] == "a" and r["lr"] == "0.001":
        r["verdict"] = "holds" if r["verdict"] != "holds" else "does not hold"
w = csv.DictWriter(open(sys.argv[1], "w", newline=""), fieldnames=list(rows[0].keys()))
w.writeheader()
w.writerows(rows)
PY
verify claim "$golden" "$work/claim"
check "changed claim: exit 1" test $rc -eq 1
check "changed claim: counted" grep -q "1 of [0-9]* claim verdicts differ" "$work/claim.out"
check "changed claim: in the report" grep -q "| a (lr 0.001) | .* \*\*differs\*\*" "$work/claim.md"

# A timing claim (e1) that changed is shown, not counted, also against a record written
# before claims.csv had its depends_on column (e1 and e2 known by id).
for variant in with without; do
  cp -r "$golden" "$work/timing-$variant"
  cp -r "$golden" "$work/ref-$variant"
  /usr/bin/python3 - "$work/timing-$variant/claims.csv" "$work/ref-$variant/claims.csv" "$variant" <<'PY'
import csv, sys
new, ref, variant = sys.argv[1:]
for path in (new, ref):
    rows = list(csv.DictReader(open(path, newline="")))
    fields = list(rows[0].keys())
    if variant == "without":
        fields.remove("depends_on")
    for r in rows:
        if path == new and r["id"] == "e1" and r["lr"] == "0.001":
            r["verdict"] = "holds" if r["verdict"] != "holds" else "does not hold"
    w = csv.DictWriter(open(path, "w", newline=""), fieldnames=fields, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
PY
  verify "timing-$variant" "$work/ref-$variant" "$work/timing-$variant"
  check "changed timing claim ($variant depends_on): exit 0" test $rc -eq 0
  check "changed timing claim ($variant depends_on): shown" grep -q "1 verdict(s) resting on measured time changed" "$work/timing-$variant.out"
done

# A subset (one seed): fine, claims not compared.
mkdir -p "$work/subset/marl,lr=0.001"
cp -r "$golden/$run" "$work/subset/$run"
verify subset "$golden" "$work/subset"
check "subset: exit 0" test $rc -eq 0
check "subset: claims not compared" grep -q "claims not compared: the new results hold 1 of the reference's $runs" "$work/subset.out"

# A report that cannot be written: exit 2, and the verdict printed all the same.
touch "$work/afile"
"$forage" verify "$golden" "$work/subset" --report "$work/afile/verification" > "$work/noreport.out" 2>&1
check "unwritable report: exit 2" test $? -eq 2
check "unwritable report: the verdict printed" grep -q "^verified 1 run(s)" "$work/noreport.out"
check "unwritable report: says so" grep -q "forage: verify: the report: cannot write" "$work/noreport.out"

# Bad input.
verify missing "$golden" "$work/nowhere"
check "missing root: exit 2" test $rc -eq 2
check "missing root: named" grep -q "nowhere is not a results directory" "$work/missing.out"
mkdir -p "$work/empty"
verify empty "$golden" "$work/empty"
check "no runs: exit 2" test $rc -eq 2
sed 's/^seeds = .*/seeds = [0]/' tests/data/tiny.toml > "$work/tiny.toml"
"$forage" run "$work/tiny.toml" --out "$work/other" --only marl/seed-0 > /dev/null 2>&1
verify other "$golden" "$work/other"
check "another suite's run: exit 2" test $rc -eq 2
check "another suite's run: named" grep -q "marl/seed-0: no such run in $golden (suite tiny)" "$work/other.out"

# Another numerics mode: bit-identical where its facts equal portable's (a CPU without
# AVX-512), else judged by the statistical rule, which the report states.
"$forage" run suites/quick.toml --out "$work/native" --numerics native --jobs 2 \
  --only "marl,lr=0.001/seed-0" --only "sharing-4x15,lr=0.001/seed-1" > /dev/null 2>&1
verify native "$golden" "$work/native"
check "native: exit 0" test $rc -eq 0
if grep -q '"openblas_core": "SkylakeX"' "$work/native/$run/manifest.json"; then
  # (a run can still come out bit-identical: not every kernel differs for every shape)
  check "native: judged statistically" grep -q " [12] agreed statistically, 0 differed" "$work/native.out"
else
  check "native: bit-identical" grep -q " 2 bit-identical" "$work/native.out"
fi
check "native: the rule stated" grep -q "Measured pooled SD over $cells reference cells" "$work/native.md"
check "native: both sides' facts" grep -q "numerics=native" "$work/native.md"

finish
