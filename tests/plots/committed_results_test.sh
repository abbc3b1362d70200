#!/usr/bin/env bash
# `make plots` on the committed results: the figures and the claims report are drawn
# without error, and the communication report is the committed one (into a temporary
# directory, so the committed outputs are not touched).
set -eu
repo=$1
python=${2:-/usr/bin/python3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$repo"
# The analysis package runs as python3 -m forage_report, plots/ on PYTHONPATH.
report() { PYTHONPATH=plots "$python" -m forage_report "$@"; }
report figures --root results --out "$out/figures" > "$out/figures.log" 2>&1 ||
  { cat "$out/figures.log"; echo "0 passed, 1 failed"; exit 1; }
report claims --root results --out "$out/claims" > "$out/claims.log" 2>&1 ||
  { cat "$out/claims.log"; echo "1 passed, 1 failed"; exit 1; }
n=$(ls "$out/figures"/*.png 2>/dev/null | wc -l)
[ -s "$out/claims.md" ] && [ "$n" -gt 0 ] || { echo "1 passed, 1 failed"; exit 1; }
# The communication study's report (no date in it) is the one committed: make plots was run
# after the last change to its code or its runs.
# Read as the Makefile reads it: stopped short only where COMMUNICATION_STOPPED says so.
stopped=$(sed -n 's/^COMMUNICATION_STOPPED ?= *//p' Makefile)
report communication --root results --out "$out/communication" --figures "" ${stopped:+--stopped} \
  > "$out/communication.log" 2>&1 &&
  cmp "$out/communication.md" results/communication.md &&
  cmp "$out/communication.csv" results/communication.csv ||
  { cat "$out/communication.log"; echo "results/communication.md or .csv is not what make plots writes now: run make plots"
    echo "2 passed, 1 failed"; exit 1; }
# The compute report, as make plots draws it when make reproduce left its estimates.
if [ -f results/estimates.csv ]; then
  report compute-floor --root results --estimates results/estimates.csv \
    --out "$out/compute" > "$out/compute.log" 2>&1 && grep -q "x the floor" "$out/compute.md" ||
    { cat "$out/compute.log"; echo "3 passed, 1 failed"; exit 1; }
  echo "4 passed, 0 failed"
else
  echo "3 passed, 0 failed"
fi
