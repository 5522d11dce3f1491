#!/usr/bin/env bash
# The cluster path, proven: stands up a one-node SLURM cluster on this Debian machine, runs the smoke preset
# through sbatch with the committed profile (workflow/profiles/slurm), checks that every job went through
# SLURM and exited 0, and compares every file under results/ with a local run, byte for byte.
#
#   sudo bash scripts/test-slurm.sh        # as root, on Debian (or a derivative) with its package registry
#
# What it does to the machine, and undoes:
#   - installs munge, slurmctld, slurmd and slurm-client (--no-install-recommends) if they are missing
#     (these stay installed);
#   - writes /etc/slurm/slurm.conf, marked as its own on the first line, and removes it at the end; it never
#     overwrites one it did not write (it stops instead);
#   - starts munged (unless one is running already, which it then uses and leaves alone), slurmctld and
#     slurmd, with their state and logs under /var/lib/edqd-test-slurm/, and stops exactly those it started
#     on any exit (Ctrl-C included), cancelling first whatever is left in its own queue;
#   - stops at once if a slurmctld or slurmd is running already: that is someone else's cluster.
# The local run and the cluster run each get their own fresh copy of the working tree (tracked and untracked,
# not ignored files) in a temporary directory, sharing this repository's .venv, so results/ here is never
# touched. The cluster has no accounting (no slurmdbd): the profile's status command is squeue, and MinJobAge
# is an hour so that squeue and scontrol still see the finished jobs when the checks run.
# It ends with a line "N passed, N failed" and exits non-zero if any check failed or it could not run here.
# Environment: EDQD_VENV (default .venv), EDQD_SLURM_TIMEOUT (seconds for the cluster run, default 1200),
# EDQD_SLURM_KEEP=1 keeps the temporary directory (its path is printed), EDQD_SLURM_LOCAL_RESULTS names a
# directory holding the results/ of a finished local smoke run of this same tree and environment (the test
# suite's, which .ci/run keeps with EDQD_SMOKE_RESULTS_COPY) to compare with instead of making the local run again.
set -uo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
VENV="${EDQD_VENV:-.venv}"
case "$VENV" in /*) ;; *) VENV="$ROOT/$VENV" ;; esac
TIMEOUT="${EDQD_SLURM_TIMEOUT:-1200}"
CONF=/etc/slurm/slurm.conf
MARK="# Written by edqd-repro's scripts/test-slurm.sh: a one-node test cluster. That script removes this file."
STATE=/var/lib/edqd-test-slurm
PACKAGES=(munge slurmctld slurmd slurm-client)

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $*"; }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }
check() { # check DESCRIPTION COMMAND...: passes when the command succeeds
  local what="$1"
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}
summary() { echo "$passed passed, $failed failed"; }
cannot() { # the machine cannot run this test: say why, and fail (never skip silently)
  fail "cannot run the SLURM test on this machine: $*"
  summary
  exit 1
}

# ---------------------------------------------------------------------------------------------------------
# what the machine must offer
# ---------------------------------------------------------------------------------------------------------
[ "$(id -u)" -eq 0 ] || cannot "it needs root (it installs packages and starts the SLURM daemons); run it with sudo"
[ -f /etc/debian_version ] && command -v apt-get >/dev/null 2>&1 && command -v dpkg-query >/dev/null 2>&1 \
  || cannot "it needs a Debian machine (apt-get and dpkg) to install SLURM"
command -v git >/dev/null 2>&1 && git -C "$ROOT" rev-parse --git-dir >/dev/null 2>&1 \
  || cannot "it copies the working tree with git; $ROOT is not a git checkout"
[ -x "$VENV/bin/python" ] || cannot "no environment at $VENV: run bash scripts/setup.sh first"
"$VENV/bin/python" -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
  || cannot "snakemake-executor-plugin-slurm is not installed in $VENV: run bash scripts/setup.sh"

missing=()
for p in "${PACKAGES[@]}"; do
  [ "$(dpkg-query -W -f '${Status}' "$p" 2>/dev/null)" = "install ok installed" ] || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "installing ${missing[*]} (apt-get, --no-install-recommends)"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >/tmp/edqd-test-slurm-apt.log 2>&1 \
    || cannot "apt-get could not install ${missing[*]} (no package registry? see /tmp/edqd-test-slurm-apt.log)"
fi

for d in slurmctld slurmd; do
  pid="$(pgrep -x "$d" | head -n 1)"
  [ -z "$pid" ] || cannot "a $d is running already (pid $pid): this script runs only a cluster of its own"
done
if [ -e "$CONF" ] && [ "$(head -n 1 "$CONF")" != "$MARK" ]; then
  cannot "$CONF exists and was not written by this script; it is left as it is"
fi

# ---------------------------------------------------------------------------------------------------------
# a one-node cluster, stopped on any exit
# ---------------------------------------------------------------------------------------------------------
MUNGED_PID="" CTLD_PID="" SLURMD_PID="" RUN_PID="" WROTE_CONF="" WORK=""
stop_pid() { # stop_pid PID NAME: SIGTERM, then SIGKILL after 15 s
  local pid="$1" i
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill "$pid" 2>/dev/null
  for i in $(seq 30); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.5; done
  echo "$2 (pid $pid) did not stop on SIGTERM; SIGKILL"
  kill -9 "$pid" 2>/dev/null
}
cleanup() {
  trap - EXIT INT TERM
  if [ -n "$RUN_PID" ] && kill -0 "$RUN_PID" 2>/dev/null; then
    kill -INT "$RUN_PID" 2>/dev/null; sleep 2; stop_pid "$RUN_PID" snakemake
  fi
  if [ -n "$CTLD_PID" ] && kill -0 "$CTLD_PID" 2>/dev/null; then
    # every job in this fresh cluster's queue is this script's
    local jobs i
    jobs="$(squeue -h -o %i 2>/dev/null)"
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null
      for i in $(seq 30); do [ -z "$(squeue -h -t R,PD,CG -o %i 2>/dev/null)" ] && break; sleep 1; done
    fi
  fi
  stop_pid "$SLURMD_PID" slurmd
  stop_pid "$CTLD_PID" slurmctld
  stop_pid "$MUNGED_PID" munged
  [ -n "$WROTE_CONF" ] && [ "$(head -n 1 "$CONF" 2>/dev/null)" = "$MARK" ] && rm -f "$CONF"
  if [ -n "$WORK" ]; then
    if [ "${EDQD_SLURM_KEEP:-0}" = 1 ]; then echo "kept $WORK"; else rm -rf "$WORK"; fi
  fi
}
trap cleanup EXIT
trap 'echo "interrupted"; summary; exit 130' INT TERM

mkdir -p "$STATE"/{ctld,spool,log}
chmod 755 "$STATE"
WORK="$(mktemp -d /tmp/edqd-test-slurm.XXXXXX)"

if ! pgrep -x munged >/dev/null; then
  [ -s /etc/munge/munge.key ] || { mungekey --create --keyfile /etc/munge/munge.key && chown munge:munge /etc/munge/munge.key \
    && chmod 400 /etc/munge/munge.key; } || cannot "no munge key and mungekey could not make one"
  install -d -o munge -g munge -m 755 /run/munge   # munged does not make its socket directory
  install -d -o munge -g munge -m 700 /var/log/munge /var/lib/munge
  setpriv --reuid=munge --regid=munge --init-groups munged --foreground >"$STATE/log/munged.log" 2>&1 &
  MUNGED_PID=$!
  for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
fi
munge -n 2>/dev/null | unmunge >/dev/null 2>&1 || cannot "munged does not answer (see $STATE/log/munged.log)"

# The node as slurmd sees this machine, with a little memory held back, so that the node is never declared
# larger than it is (slurmd would drain it).
node="$(slurmd -C | head -n 1)"
host="$(sed -n 's/^NodeName=\([^ ]*\).*/\1/p' <<<"$node")"
mem="$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node")"
[ -n "$host" ] && [ -n "$mem" ] || cannot "slurmd -C did not describe this machine: $node"
node="$(sed "s/RealMemory=[0-9]*/RealMemory=$((mem * 9 / 10))/" <<<"$node")"
mkdir -p /etc/slurm
cat >"$CONF" <<EOF
$MARK
# No accounting (no slurmdbd), no cgroups: the smallest cluster that runs sbatch jobs like a real one.
ClusterName=edqdtest
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
# squeue and scontrol see a finished job for MinJobAge seconds: the plugin's squeue status needs 120 at least
MinJobAge=3600
$node State=UNKNOWN
PartitionName=edqd Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
WROTE_CONF=1

slurmctld -D -c >"$STATE/log/slurmctld.out" 2>&1 &
CTLD_PID=$!
for _ in $(seq 60); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.5; done
slurmd -D >"$STATE/log/slurmd.out" 2>&1 &
SLURMD_PID=$!
state=""
for _ in $(seq 120); do
  state="$(sinfo -h -n "$host" -o %T 2>/dev/null)"
  [ "$state" = idle ] && break
  sleep 0.5
done
check "one-node SLURM cluster up (node $host $state, $(sed -n 's/.*\(CPUs=[0-9]*\).*/\1/p' <<<"$node"), RealMemory=$((mem * 9 / 10)))" \
  test "$state" = idle
[ "$state" = idle ] || { tail -n 20 "$STATE"/log/*.log; summary; exit 1; }

# ---------------------------------------------------------------------------------------------------------
# the smoke preset, locally and through sbatch, each in a fresh copy of the working tree
# ---------------------------------------------------------------------------------------------------------
copy_tree() {
  mkdir -p "$1"
  (cd "$ROOT" && git ls-files -z --cached --others --exclude-standard | tar --null --ignore-failed-read -T - -cf -) \
    | tar -xf - -C "$1"
}
run_in() { # run_in DIR LOG TIMEOUT ARGS...: snakemake ARGS in DIR, in the background so that a signal stops it
  local dir="$1" log="$2" limit="$3" rc
  shift 3
  (cd "$dir" && PATH="$VENV/bin:$PATH" exec timeout -s INT -k 60 "$limit" "$VENV/bin/python" -m snakemake "$@") \
    >"$log" 2>&1 &
  RUN_PID=$!
  wait "$RUN_PID"
  rc=$?
  RUN_PID=""
  return "$rc"
}
copy_tree "$WORK/local"
copy_tree "$WORK/cluster"

t0=$SECONDS
if [ -n "${EDQD_SLURM_LOCAL_RESULTS:-}" ] && [ -d "$EDQD_SLURM_LOCAL_RESULTS/results" ]; then
  cp -a "$EDQD_SLURM_LOCAL_RESULTS/results" "$WORK/local/results"
  local_s="taken from $EDQD_SLURM_LOCAL_RESULTS, made by the test suite's smoke run"
  check "local run (--cores 2, smoke preset): $local_s, $(find "$WORK/local/results" -type f | wc -l) files" true
else
  run_in "$WORK/local" "$WORK/local.log" 1800 --workflow-profile workflow/profiles/default --cores 2 --config preset=smoke
  rc=$?
  local_s="$((SECONDS - t0)) s"
  check "local run (--cores 2, smoke preset): exit $rc in ${local_s}" test "$rc" -eq 0
  [ "$rc" -eq 0 ] || tail -n 30 "$WORK/local.log"
fi

t0=$SECONDS
run_in "$WORK/cluster" "$WORK/cluster.log" "$TIMEOUT" --workflow-profile workflow/profiles/slurm --config preset=smoke
rc=$?
cluster_s=$((SECONDS - t0))
if [ "$rc" -eq 124 ]; then
  fail "cluster run did not end within ${TIMEOUT} s (a hang, e.g. the status command does not see finished jobs)"
else
  check "cluster run (workflow/profiles/slurm, smoke preset): exit $rc in ${cluster_s} s" test "$rc" -eq 0
fi
[ "$rc" -eq 0 ] || tail -n 40 "$WORK/cluster.log"

# ---------------------------------------------------------------------------------------------------------
# every job through SLURM, each exit 0
# ---------------------------------------------------------------------------------------------------------
mapfile -t ids < <(sed -n 's/.*has been submitted with SLURM jobid \([0-9]*\).*/\1/p' "$WORK/cluster.log")
# A job Snakemake runs itself prints "localrule NAME:", or, for a rule with a message, only "Job N: MESSAGE";
# the target `all` has one ("all: the default target is complete ..."), so it is found by that line.
mapfile -t local_rules < <({ sed -n 's/^localrule \([A-Za-z_0-9]*\):.*/\1/p' "$WORK/cluster.log"
                             sed -n 's/^Job [0-9]*: \(all\): .*/\1/p' "$WORK/cluster.log"; } | sort -u)
check "${#ids[@]} SLURM jobs submitted" test "${#ids[@]}" -gt 0
check "no job ran outside SLURM but the target rule (local rules: ${local_rules[*]:-none})" \
  test "${local_rules[*]:-}" = all
not_ok=()
for id in "${ids[@]}"; do
  line="$(scontrol -o show job "$id" 2>/dev/null)"
  jstate="$(sed -n 's/.* JobState=\([^ ]*\).*/\1/p' <<<"$line")"
  jexit="$(sed -n 's/.* ExitCode=\([^ ]*\).*/\1/p' <<<"$line")"
  [ "$jstate" = COMPLETED ] && [ "$jexit" = 0:0 ] || not_ok+=("$id:${jstate:-unknown}:${jexit:-?}")
  # for the record: what each SLURM job asked for and how long it ran
  sed -n 's/.* \(RunTime=[^ ]*\) \(TimeLimit=[^ ]*\).* \(NumCPUs=[^ ]*\).*/\1 \2 \3/p' <<<"$line" \
    | sed "s/^/  SLURM job $id ($(sed -n 's/.* Comment=\([^ ]*\).*/\1/p' <<<"$line")): /"
done
check "every SLURM job COMPLETED with ExitCode 0:0 (not: ${not_ok[*]:-none})" test "${#not_ok[@]}" -eq 0
queued="$(squeue -h -t all -o %i 2>/dev/null | wc -l)"
check "the cluster ran exactly the submitted jobs ($queued in its queue, ${#ids[@]} submitted)" test "$queued" -eq "${#ids[@]}"
jobs_line="$(grep -m 1 -E '^total +[0-9]+' "$WORK/cluster.log" | awk '{print $2}')"
echo "the cluster run: ${jobs_line:-?} Snakemake jobs in ${#ids[@]} SLURM jobs, ${cluster_s} s wall (local: ${local_s})"

# ---------------------------------------------------------------------------------------------------------
# results/ byte for byte
# ---------------------------------------------------------------------------------------------------------
list() { (cd "$1" && find results -type f | LC_ALL=C sort); }
list "$WORK/local" >"$WORK/local.files"
list "$WORK/cluster" >"$WORK/cluster.files"
n="$(wc -l <"$WORK/local.files")"
check "the same $n files under results/ in both runs" \
  diff "$WORK/local.files" "$WORK/cluster.files"
differ=()
while IFS= read -r f; do
  [ -f "$WORK/cluster/$f" ] && cmp -s "$WORK/local/$f" "$WORK/cluster/$f" || differ+=("$f")
done <"$WORK/local.files"
check "every file under results/ byte-identical to the local run ($((n - ${#differ[@]})) of $n; differ: ${differ[*]:-none})" \
  test "$n" -gt 0 -a "${#differ[@]}" -eq 0

summary
[ "$failed" -eq 0 ]
