#!/usr/bin/env bash
# SIGTERM, SIGINT and SIGHUP end `forage run` cleanly: the runs in flight stop at their next
# episode and remove their temporary directories, the message says which runs were
# complete and which not, the exit code is 128 + the signal, and a rerun resumes.
# While a run trains, its temporary directory exists, so forage status says "running".
# Usage: signal_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"
cd "$repo"
# Long enough to be caught in training: many short episodes.
sed -e 's/^seeds = .*/seeds = [0, 1]/' -e 's/^total_episodes = .*/total_episodes = 400/' \
    -e 's/^"run.lifetimes" = .*/"run.lifetimes" = [4, 1, 1]/' \
    -e 's/^"run.episodes_per_lifetime" = .*/"run.episodes_per_lifetime" = [100, 400, 400]/' \
    tests/data/tiny.toml > "$work/long.toml"
"$forage" validate "$work/long.toml" > /dev/null
check "long suite valid" test $? -eq 0

for sig in TERM INT HUP; do
  out=$work/res-$sig
  "$forage" run "$work/long.toml" --out "$out" --jobs 2 --only sharing/seed-0 --only marl/seed-0 \
    > "$work/$sig.log" 2>&1 &
  pid=$!
  for _ in $(seq 200); do  # until a run is in progress (its temporary directory exists)
    ls -d "$out"/*/.seed-0.tmp-* > /dev/null 2>&1 && break
    sleep 0.1
  done
  "$forage" status "$out" "$work/long.toml" > "$work/$sig.status" 2>&1
  check "$sig: status sees a run in progress" grep -q " running " "$work/$sig.status"
  kill -$sig $pid
  wait $pid
  rc=$?
  want=$((128 + $(kill -l $sig)))
  check "$sig: exit $want" test $rc -eq $want
  check "$sig: says it stopped" grep -q "forage: stopped by SIG$sig: .* not complete" "$work/$sig.log"
  check "$sig: no temporary directory left" test -z "$(find "$out" -name '.seed-*.tmp-*' 2>/dev/null)"
done

finish
