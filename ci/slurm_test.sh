#!/usr/bin/env bash
# `make test-slurm`: forage submit on a real, single-node Slurm cluster brought up on this
# machine from Debian's packages, checked against a local run of the same suite.
#
#   - installs slurmctld, slurmd, slurm-client and munge if missing (needs root);
#   - no systemd: runs munged (as the munge user), slurmctld -D and slurmd -D as children
#     of this script, on loopback only, with a slurm.conf of its own (SLURM_CONF), and
#     stops them by PID on exit;
#   - runs suites/quick.toml locally and with `forage submit` (two runs per task, two
#     tasks at a time), waits for the job, and checks the results are byte-identical
#     apart from timing columns; then `forage status`, resubmitting a removed run, a
#     second submit with nothing to do, and sbatch's errors.
#
# Usage: bash ci/slurm_test.sh [FORAGE]      (default: build/forage of this checkout)
# Prints one line per check and "N passed, M failed"; exits non-zero on any failure.
# About 2 minutes on the 2-core project machine. Environment:
#   SLURM_TEST_SEEDS="0"     the quick suite with these seeds instead (half the time)
#   SLURM_TEST_JOB_TIMEOUT   seconds to wait for a job (default 900); every wait is bounded
#   SLURM_TEST_KEEP=1        keep the work directory (results, logs, slurm.conf)
#   SLURM_TEST_CTLD_PORT, SLURM_TEST_SLURMD_PORT   loopback ports (16817, 16818)
set -u

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
forage=${1:-$repo/build/forage}
seeds=${SLURM_TEST_SEEDS:-}
job_timeout=${SLURM_TEST_JOB_TIMEOUT:-900}
ctld_port=${SLURM_TEST_CTLD_PORT:-16817}
slurmd_port=${SLURM_TEST_SLURMD_PORT:-16818}
t_start=$(date +%s)

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "ok   $1"; }
fail() {
  failed=$((failed + 1))
  echo "FAIL $1"
  if [ -n "${2:-}" ]; then printf '%s\n' "$2" | sed 's/^/       /'; fi
}
note() { echo "--   $*"; }

work=""
ctld_pid=""
slurmd_pid=""
munged_pid=""
policy_rc=""
jobs_submitted=()

# Stops what this script started, by PID: jobs first, then the daemons.
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ ${#jobs_submitted[@]} -gt 0 ] && [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2>/dev/null; then
    for j in "${jobs_submitted[@]}"; do timeout 10 scancel "$j" >/dev/null 2>&1; done
    for _ in $(seq 1 20); do
      [ -z "$(timeout 10 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for name in slurmd ctld munged; do
    local var="${name}_pid"
    local pid=${!var}
    [ -n "$pid" ] || continue
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 1 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  [ -n "$policy_rc" ] && rm -f "$policy_rc"
  if [ -n "$work" ]; then
    if [ "$failed" -eq 0 ] && [ "$rc" -eq 0 ] && [ -z "${SLURM_TEST_KEEP:-}" ]; then
      rm -rf "$work"
    else
      echo "--   kept for inspection: $work (daemon logs in $work/log)"
    fi
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

finish() {
  echo "slurm test took $(( $(date +%s) - t_start )) s"
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}

# wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND every half second.
wait_for() {
  local limit=$1 what=$2
  shift 2
  local deadline=$(( $(date +%s) + limit ))
  while [ "$(date +%s)" -lt "$deadline" ]; do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.5
  done
  note "timed out after ${limit}s waiting for $what"
  return 1
}

show_logs() {
  for f in "$work"/log/*; do
    [ -f "$f" ] || continue
    echo "----- $f (last 25 lines)"
    tail -n 25 "$f"
  done
}

if [ "$(id -u)" -ne 0 ]; then
  fail "runs as root (installs packages, starts munged, slurmctld and slurmd)"
  finish
fi
if [ ! -x "$forage" ]; then
  fail "forage binary exists: $forage (make build)"
  finish
fi
forage=$(realpath "$forage")
work=$(mktemp -d "${TMPDIR:-/tmp}/forage-slurm-test.XXXXXX")
chmod 755 "$work"
mkdir -p "$work/log" "$work/run"
chmod 1777 "$work/log"  # munged and slurmctld (their own users) log here

# ---- packages -------------------------------------------------------------------
packages=(slurmctld slurmd slurm-client munge)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  note "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # No init system here: keep the packages' scripts from starting daemons of their own.
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    policy_rc=/usr/sbin/policy-rc.d
    printf '#!/bin/sh\nexit 101\n' > "$policy_rc"
    chmod 755 "$policy_rc"
  fi
  apt_install() {
    timeout 900 apt-get install -y -q --no-install-recommends "${missing[@]}" >>"$work/log/apt.log" 2>&1
  }
  if ! apt_install; then
    timeout 600 apt-get update -q >>"$work/log/apt.log" 2>&1
    apt_install
  fi
  [ -n "$policy_rc" ] && rm -f "$policy_rc" && policy_rc=""
fi
ok_pkgs=1
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || ok_pkgs=0
done
if [ "$ok_pkgs" -eq 1 ]; then
  pass "packages installed: ${packages[*]}"
else
  fail "packages installed: ${packages[*]}" "$(tail -n 20 "$work/log/apt.log" 2>/dev/null)"
  finish
fi
export PATH=/usr/sbin:/usr/bin:/sbin:/bin:$PATH

# ---- munge ------------------------------------------------------------------------
getent passwd munge >/dev/null || { fail "the munge user exists"; finish; }
# setpriv execs munged itself, so $! is munged's PID (runuser would stand in between).
as_munge=(runuser -u munge --)
command -v setpriv >/dev/null && as_munge=(setpriv --reuid=munge --regid=munge --init-groups)
munge_works() { munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; }
mkdir -p /run/munge /var/lib/munge /var/log/munge /etc/munge
chown munge:munge /run/munge /var/lib/munge /var/log/munge /etc/munge
chmod 0755 /run/munge
chmod 0700 /etc/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then
  if command -v mungekey >/dev/null; then
    mungekey --create --keyfile=/etc/munge/munge.key --force >/dev/null 2>&1 ||
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  else
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
if munge_works; then
  note "a munged is already running; using it"
else
  "${as_munge[@]}" /usr/sbin/munged --foreground --force \
    --log-file="$work/log/munged.log" >"$work/log/munged.out" 2>&1 &
  munged_pid=$!
fi
if wait_for 20 "munged" munge_works; then
  pass "munge credentials work"
else
  fail "munge credentials work" "$(tail -n 20 "$work/log/munged.out" "$work/log/munged.log" 2>/dev/null)"
  finish
fi

# ---- slurm ------------------------------------------------------------------------
getent passwd slurm >/dev/null ||
  useradd --system --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin slurm
host=$(hostname -s)
cpus=$(nproc)
avail_mb=$(awk '/^MemAvailable:/ {print int($2 / 1024)}' /proc/meminfo)
real_mb=$(( avail_mb * 9 / 10 ))
[ "$real_mb" -lt 1 ] && real_mb=1
for port in "$ctld_port" "$slurmd_port"; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    fail "port $port is free (set SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT)"
    finish
  fi
done
mkdir -p /var/spool/slurmctld /var/spool/slurmd
chown slurm:slurm /var/spool/slurmctld
chmod 0755 /var/spool/slurmctld
chown slurm:slurm "$work/run"
conf=$work/slurm.conf
cat > "$conf" <<EOF
# Written by ci/slurm_test.sh: one node, loopback only, no accounting.
ClusterName=forage-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmdParameters=config_overrides
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$real_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
chmod 0644 "$conf"
export SLURM_CONF=$conf
# Niced: the tasks inherit slurmd's priority and share the machine politely.
nice -n 10 slurmctld -D -c -f "$conf" >"$work/log/slurmctld.out" 2>&1 &
ctld_pid=$!
if wait_for 30 "slurmctld" bash -c 'scontrol ping | grep -q UP'; then
  pass "slurmctld answers (pid $ctld_pid, port $ctld_port)"
else
  fail "slurmctld answers" "$(show_logs)"
  finish
fi
nice -n 10 slurmd -D -N "$host" -f "$conf" >"$work/log/slurmd.out" 2>&1 &
slurmd_pid=$!
node_idle() { [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ]; }
if wait_for 60 "node $host idle" node_idle; then
  pass "node $host is idle ($cpus CPUs, RealMemory=$real_mb)"
else
  fail "node $host is idle" "$(sinfo 2>&1; scontrol show node "$host" 2>&1; show_logs)"
  finish
fi

# ---- the suite, locally and on Slurm ----------------------------------------------
suite=$work/quick.toml
if [ -n "$seeds" ]; then
  sed "s/^seeds = .*/seeds = [$seeds]/" "$repo/suites/quick.toml" > "$suite"
else
  cp "$repo/suites/quick.toml" "$suite"
fi
local_out=$work/local
slurm_out=$work/on-slurm
nruns=$("$forage" list "$suite" | awk '{for (i = 2; i <= NF; i++) if ($i == "run(s)") n += $(i - 1)} END {print n + 0}')
note "suite: quick$([ -n "$seeds" ] && echo " with seeds [$seeds]"), $nruns runs"

t0=$(date +%s)
if timeout 1800 nice "$forage" run "$suite" --out "$local_out" --jobs 2 >"$work/log/local-run.log" 2>&1; then
  pass "local run ($(( $(date +%s) - t0 )) s)"
else
  fail "local run" "$(tail -n 20 "$work/log/local-run.log")"
fi

# Dry run: the script on stdout, nothing written.
"$forage" submit "$suite" --out "$slurm_out" --dry-run --array-limit 2 >"$work/dry.out" 2>"$work/dry.err"
rc=$?
if [ "$rc" -eq 0 ] && grep -q '^#SBATCH --array=0-[0-9]*%2$' "$work/dry.out" && [ ! -e "$slurm_out" ]; then
  pass "submit --dry-run prints the script and writes nothing"
else
  fail "submit --dry-run prints the script and writes nothing" "rc=$rc $(cat "$work/dry.out" "$work/dry.err")"
fi

# wait_job ID [WATCH]: until the job has left the queue. With WATCH, `forage status` of
# the Slurm results at every poll: the most runs it saw running, and every summary that
# had a failed or interrupted run.
seen_running=0
seen_bad=""
wait_job() {
  local job=$1 watch=${2:-} deadline=$(( $(date +%s) + job_timeout ))
  while [ "$(date +%s)" -lt "$deadline" ]; do
    local q
    if q=$(timeout 20 squeue -h -j "$job" -o %i 2>/dev/null); then
      [ -z "$q" ] && return 0
    fi
    if [ -n "$watch" ]; then
      local summary n
      summary=$(timeout 20 "$forage" status "$slurm_out" "$suite" 2>&1 | tail -n 1)
      n=$(printf '%s' "$summary" | sed -n 's/.* \([0-9][0-9]*\) running,.*/\1/p')
      [ -n "$n" ] && [ "$n" -gt "$seen_running" ] && seen_running=$n
      printf '%s' "$summary" | grep -Eq ' (0 interrupted, 0 failed),' || seen_bad+="$summary"$'\n'
    fi
    sleep 2
  done
  note "job $job still queued after ${job_timeout}s"
  return 1
}

# submit ARGS...: runs forage submit, sets rc, out, err and job.
submit() {
  "$forage" submit "$@" >"$work/submit.out" 2>"$work/submit.err"
  rc=$?
  out=$(cat "$work/submit.out")
  err=$(cat "$work/submit.err")
  job=$(sed -n 's/^submitted job \([0-9][0-9]*\):.*/\1/p' "$work/submit.out" | head -n 1)
  [ -n "$job" ] && jobs_submitted+=("$job")
}

t0=$(date +%s)
submit "$suite" --out "$slurm_out" --partition debug --time 30 --array-limit 2 --runs-per-task 2
if [ "$rc" -eq 0 ] && [ -n "$job" ] && [[ "$out" == *"squeue -j $job"* ]] && [[ "$out" == *"status $slurm_out"* ]]; then
  pass "submit: job $job, and how to follow it"
else
  fail "submit prints the job id and how to follow it" "rc=$rc
stdout: $out
stderr: $err"
  finish
fi
ntasks=$(( (nruns + 1) / 2 ))
if wait_job "$job" watch; then
  pass "job $job finished ($(( $(date +%s) - t0 )) s, $ntasks array tasks)"
else
  fail "job $job finished within ${job_timeout}s" "$(squeue 2>&1; show_logs)"
fi
if [ -z "$seen_bad" ]; then
  pass "status while the job ran: nothing failed or interrupted (at most $seen_running running)"
else
  fail "status while the job ran: nothing failed or interrupted" "$seen_bad"
fi
logs=$(ls "$slurm_out"/.slurm/"${job}"_*.out 2>/dev/null | wc -l)
ended_ok=$(cat "$slurm_out"/.slurm/"${job}"_*.out 2>/dev/null | grep -c '^forage-task: end .* rc=0$')
if [ "$logs" -eq "$ntasks" ] && [ "$ended_ok" -eq "$ntasks" ]; then
  pass "every task ($ntasks) logged under .slurm/ and ended with 0"
else
  fail "every task ($ntasks) logged under .slurm/ and ended with 0" \
    "$logs logs, $ended_ok ended with 0
$(tail -n 5 "$slurm_out"/.slurm/*.out 2>/dev/null)"
fi

# compare: every file of the local run has its twin under Slurm, and no more, and the
# contents agree with timing apart (forage verify, as the regression checks use).
compare() {
  local label=$1 a b msg
  a=$(cd "$local_out" && find . -path ./.slurm -prune -o -type f -print | sort)
  b=$(cd "$slurm_out" && find . -path ./.slurm -prune -o -type f -print | sort)
  if [ "$a" != "$b" ]; then
    fail "$label: the same files" "$(diff <(printf '%s\n' "$a") <(printf '%s\n' "$b") | head -n 20)"
    return
  fi
  if msg=$("$forage" verify "$local_out" "$slurm_out" --report "$work/verify" 2>&1) &&
     grep -q " bit-identical, 0 agreed statistically, 0 differed" <<< "$msg"; then
    pass "$label: byte-identical to the local run ($(head -n 1 <<< "$msg" | sed 's/.*: \([0-9]* bit-identical\).*/\1/'))"
  else
    fail "$label: byte-identical to the local run (timing columns apart)" "$msg"
  fi
}
compare "results on Slurm"
nmanifests=$(find "$slurm_out" -name manifest.json | wc -l)
[ "$nmanifests" -eq "$nruns" ] && pass "$nruns runs under Slurm" || fail "$nruns runs under Slurm" "$nmanifests manifests"

summary_all_done="$nruns runs: $nruns done, 0 running, 0 interrupted, 0 failed, 0 damaged, 0 missing"
"$forage" status "$slurm_out" "$suite" >"$work/status.out" 2>&1
rc=$?
if [ "$rc" -eq 0 ] && [ "$(tail -n 1 "$work/status.out")" = "$summary_all_done" ]; then
  pass "status with the suite: all done"
else
  fail "status with the suite: all done" "rc=$rc $(cat "$work/status.out")"
fi
"$forage" status "$slurm_out" >"$work/status.out" 2>&1
rc=$?
if [ "$rc" -eq 0 ] && [ "$(tail -n 1 "$work/status.out")" = "$summary_all_done" ]; then
  pass "status from the directory alone: all done"
else
  fail "status from the directory alone: all done" "rc=$rc $(cat "$work/status.out")"
fi

scripts_before=$(ls "$slurm_out"/.slurm/*.sbatch | wc -l)
submit "$suite" --out "$slurm_out"
if [ "$rc" -eq 0 ] && [[ "$out" == *"nothing to submit"* ]] && [ -z "$job" ] &&
   [ "$(ls "$slurm_out"/.slurm/*.sbatch | wc -l)" -eq "$scripts_before" ]; then
  pass "second submit: nothing to do"
else
  fail "second submit: nothing to do" "rc=$rc
stdout: $out
stderr: $err"
fi

# A partly done suite: only what is missing goes.
gone=$(cd "$slurm_out" && find . -path ./.slurm -prune -o -name manifest.json -print | sort | head -n 1)
gone=${gone#./}
gone=${gone%/manifest.json}
rm -rf "${slurm_out:?}/$gone"
"$forage" status "$slurm_out" "$suite" >"$work/status.out" 2>&1
if [ -n "$(awk -v id="$gone" '$1 == id && $2 == "missing"' "$work/status.out")" ] &&
   [ "$(tail -n 1 "$work/status.out")" = "$nruns runs: $((nruns - 1)) done, 0 running, 0 interrupted, 0 failed, 0 damaged, 1 missing" ]; then
  pass "status: the removed run is missing"
else
  fail "status: the removed run ($gone) is missing" "$(cat "$work/status.out")"
fi
"$forage" submit "$suite" --out "$slurm_out" --dry-run >"$work/dry.out" 2>/dev/null
in_script=$(sed -n '/^runs=($/,/^)$/p' "$work/dry.out" | sed '1d;$d')
if [ "$in_script" = "  '$gone'" ] && grep -q '^#SBATCH --array=0-0$' "$work/dry.out"; then
  pass "submit on a partly done suite: only the missing run"
else
  fail "submit on a partly done suite: only the missing run ($gone)" "$(cat "$work/dry.out")"
fi
t0=$(date +%s)
submit "$suite" --out "$slurm_out"
if [ "$rc" -eq 0 ] && [ -n "$job" ] && wait_job "$job" && [ -f "$slurm_out/$gone/manifest.json" ]; then
  pass "resubmitted the missing run: job $job ($(( $(date +%s) - t0 )) s)"
else
  fail "resubmitted the missing run" "rc=$rc $out $err"
fi
compare "after resubmission"

# sbatch's own errors reach the user.
submit "$suite" --out "$work/elsewhere" --partition no-such-partition
if [ "$rc" -ne 0 ] && [[ "$err" == *"sbatch failed"* ]] && [[ "$err" == *"artition"* ]]; then
  pass "submit to an unknown partition: sbatch's error shown, non-zero exit"
else
  fail "submit to an unknown partition: sbatch's error shown, non-zero exit" "rc=$rc
stdout: $out
stderr: $err"
fi
PATH=/nonexistent "$forage" submit "$suite" --out "$work/elsewhere2" >"$work/submit.out" 2>"$work/submit.err"
rc=$?
if [ "$rc" -ne 0 ] && grep -q "sbatch" "$work/submit.err"; then
  pass "submit without sbatch on PATH: a clear error"
else
  fail "submit without sbatch on PATH: a clear error" "rc=$rc $(cat "$work/submit.out" "$work/submit.err")"
fi

[ "$failed" -eq 0 ] || show_logs
finish
