#!/usr/bin/env bash
# End-to-end test of profiles/slurm on a real, single-node Slurm started on this machine.
#
#   sudo tests/cluster/slurm_e2e.sh        (as root; installs slurm-wlm and munge when missing)
#
# 1. starts munged, slurmctld and slurmd on localhost (slurm.conf generated for this machine's
#    cores and memory, select/cons_tres, one partition, job-completion log for `sacct -c`);
# 2. runs the small study of tests/cluster/study.yaml (one scene: terrain, runout, two coarse
#    reservoir cases in one group job) through Slurm with profiles/slurm, and the same
#    study locally with profiles/local as the reference (at the same time: the Slurm run mostly waits);
# 3. cancels the reservoir group job with scancel while it runs, with retries 1: Snakemake must
#    submit it again, and when that job is cancelled too, report it and fail while the other jobs
#    finish; the rerun must set out to do only the group's two cases, in one Slurm job;
# 4. checks with `sacct -c` that every job ran in Slurm, completed, with the cpus its rule asked
#    for, that numba in each job used the rule's threads, and that the outputs equal the local
#    run's (every netCDF variable identical);
# 5. stops the cluster and exits 0 only if all of that holds.
#
# Exit status: 0 passed; 77 skipped because this machine cannot host the test cluster (not root,
# Slurm or munge not installable, a Slurm of its own already configured or running); anything else
# a failure (the reason is the last "FAIL:" line).
#
# Environment: PYTHON (interpreter with dfpipe[cluster]; default .venv/bin/python, else python3),
# NUMBA_CACHE_DIR (reused when set: CI passes the cache the test suite filled),
# SLURM_E2E_RUN_TIMEOUT (s a Snakemake run, default 600), SLURM_E2E_INSTALL_TIMEOUT (s for apt-get,
# default 240), SLURM_E2E_TIMING=1 for timings (10 bare sbatch jobs for submission to start; the
# local run alone; one more Slurm run of the whole study from nothing), SLURM_E2E_DEFAULT_STUDY=1
# also runs the default study (config/config.yaml) locally and through Slurm, for their wall times
# (minutes; outputs compared, jobs checked), SLURM_E2E_KEEP=1 keeps the
# work folder, SLURM_E2E_REPORT=FILE writes the timings (markdown).
set -Eeuo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
HERE=$ROOT/tests/cluster
PY=${PYTHON:-}
if [[ -z $PY ]]; then
  if [[ -x $ROOT/.venv/bin/python ]]; then PY=$ROOT/.venv/bin/python; else PY=$(command -v python3); fi
fi
CONF=/etc/slurm/slurm.conf   # the default path: the job-step srun inside each job reads it
MARK="# written by dfpipe tests/cluster/slurm_e2e.sh"
PORT_CTLD=${SLURM_E2E_CTLD_PORT:-16817}
PORT_D=${SLURM_E2E_SLURMD_PORT:-16818}
T0=$(date +%s)
STARTED=()      # daemons this script started: "name:pidfile"
WORK=""
FAILED=1

say() { printf '[slurm-e2e %4ds] %s\n' "$(( $(date +%s) - T0 ))" "$*"; }
die() { say "FAIL: $*"; exit 1; }
SKIP=77
skip() { say "SKIP: $*"; exit "$SKIP"; }

# wait_for SECONDS DESCRIPTION COMMAND...: poll every 0.5 s until COMMAND succeeds
wait_for() {
  local limit=$1 what=$2; shift 2
  local end=$(( $(date +%s) + limit ))
  until "$@" > /dev/null 2>&1; do
    (( $(date +%s) < end )) || die "timed out after ${limit} s waiting for $what"
    sleep 0.5
  done
}

cleanup() {
  local rc=$?
  set +e
  trap - EXIT
  trap '' INT TERM   # finish stopping the cluster even when a time limit signals again
  local run
  for run in "${SNAKE_PID:-}" "${LOCAL_PID:-}"; do    # a Snakemake run still going: stop it
    if [[ -n $run ]] && kill -0 "$run" 2>/dev/null; then
      pkill -TERM -P "$run" 2>/dev/null; kill "$run" 2>/dev/null; wait "$run" 2>/dev/null
    fi
  done
  if command -v squeue > /dev/null && [[ ${#STARTED[@]} -gt 0 ]]; then
    scancel --quiet --user=root 2>/dev/null
  fi
  local i
  for (( i=${#STARTED[@]}-1; i>=0; i-- )); do      # slurmd, slurmctld, munged: reverse start order
    local name=${STARTED[$i]%%:*} pidfile=${STARTED[$i]#*:} pid
    pid=$(cat "$pidfile" 2>/dev/null) || continue
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 1 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    if kill -0 "$pid" 2>/dev/null; then say "$name ($pid) did not stop in 10 s: SIGKILL"; kill -9 "$pid"; fi
  done
  if [[ ${#STARTED[@]} -gt 0 ]]; then
    if pgrep -x slurmctld > /dev/null || pgrep -x slurmd > /dev/null; then
      say "a slurmctld or slurmd is still running after the stop"; [[ $rc -ne 0 ]] || rc=1
    else
      say "cluster stopped (slurmd, slurmctld, munged)"
    fi
  fi
  if [[ -f $CONF ]] && head -1 "$CONF" | grep -qF "$MARK"; then rm -f "$CONF"; fi
  if [[ $rc -eq $SKIP ]]; then
    [[ -z $WORK ]] || rm -rf "$WORK"
    say "slurm e2e skipped after $(( $(date +%s) - T0 )) s"
  elif [[ $rc -ne 0 || $FAILED -ne 0 ]]; then
    if [[ -n $WORK && -d $WORK/state/log ]]; then
      for f in "$WORK"/state/log/*.log "$WORK"/state/munge-key/munged.log; do [[ -f $f ]] && { say "--- last lines of $f"; tail -n 15 "$f"; }; done
    fi
    say "slurm e2e FAILED (exit ${rc}); work folder ${WORK:-none} kept"
    [[ $rc -ne 0 ]] || rc=1
  else
    [[ ${SLURM_E2E_KEEP:-0} == 1 || -z $WORK ]] || rm -rf "$WORK"
    say "slurm e2e passed in $(( $(date +%s) - T0 )) s"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- prerequisites (a machine that cannot have them skips; see the exit status above) ----------
[[ $(id -u) -eq 0 ]] || skip "must run as root (it installs packages and starts slurmctld/slurmd)"
need=(munged mungekey slurmctld slurmd sbatch srun squeue sacct scancel sinfo)
missing=0
for c in "${need[@]}"; do command -v "$c" > /dev/null || missing=1; done
if (( missing )); then
  command -v apt-get > /dev/null || skip "Slurm is not installed and there is no apt-get to install it"
  limit=${SLURM_E2E_INSTALL_TIMEOUT:-240}
  say "installing slurm-wlm and munge (apt-get, at most $limit s)"
  t=$(date +%s)
  export DEBIAN_FRONTEND=noninteractive
  apt=(timeout "$limit" apt-get -o DPkg::Lock::Timeout=60)
  "${apt[@]}" update -qq > "/tmp/slurm-e2e-apt.log" 2>&1 \
    || { tail -n 5 /tmp/slurm-e2e-apt.log; skip "apt-get update failed (log /tmp/slurm-e2e-apt.log)"; }
  "${apt[@]}" install -y -qq --no-install-recommends slurm-wlm munge >> "/tmp/slurm-e2e-apt.log" 2>&1 \
    || { tail -n 5 /tmp/slurm-e2e-apt.log; skip "apt-get install slurm-wlm munge failed (log /tmp/slurm-e2e-apt.log)"; }
  for c in "${need[@]}"; do command -v "$c" > /dev/null || skip "$c still missing after installing slurm-wlm and munge"; done
  say "installed in $(( $(date +%s) - t )) s"
fi
"$PY" -c "import dfpipe, snakemake_executor_plugin_slurm" 2> /dev/null \
  || die "$PY lacks dfpipe or the Slurm executor plugin: pip install -e '.[cluster]'"
SNAKEMAKE=("$PY" -m snakemake)
if [[ -f $CONF ]] && ! head -1 "$CONF" | grep -qF "$MARK"; then
  skip "$CONF exists and is not this test's: a real Slurm is configured here, not touching it"
fi
for d in slurmctld slurmd; do pgrep -x "$d" > /dev/null && skip "a $d is already running on this machine"; done

WORK=$(mktemp -d /tmp/dfpipe-slurm-e2e.XXXXXX)
chmod 755 "$WORK"
S=$WORK/state
mkdir -p "$S"/{ctld,spool,log,munge-key,munge-run}
chown munge:munge "$S/munge-key" "$S/munge-run"
chmod 700 "$S/munge-key"; chmod 755 "$S/munge-run"
# numba compiles once per stage; a cache from an earlier run (CI: the test suite's) is reused
export MPLBACKEND=Agg NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$WORK/numba_cache}
RUN_TIMEOUT=${SLURM_E2E_RUN_TIMEOUT:-600}   # s, each Snakemake run
unset SLURM_CONF

# --- munge and Slurm -----------------------------------------------------------------------------
say "starting munged (own key and socket under $S)"
runuser -u munge -- mungekey --create --keyfile="$S/munge-key/munge.key" > /dev/null
runuser -u munge -- munged --socket="$S/munge-run/munge.socket" --key-file="$S/munge-key/munge.key" \
  --pid-file="$S/munge-run/munged.pid" --log-file="$S/munge-key/munged.log" --seed-file="$S/munge-key/seed" \
  || die "munged did not start"
STARTED+=("munged:$S/munge-run/munged.pid")
wait_for 20 "munged" munge --socket="$S/munge-run/munge.socket" --no-input

NCPU=$(nproc)
MEM_MB=$(free -m | awk '/^Mem:/ {print int($2 * 0.9)}')   # slurmd drains a node that has less than RealMemory
say "writing $CONF: localhost, CPUs=$NCPU, RealMemory=$MEM_MB MB, ports $PORT_CTLD/$PORT_D"
mkdir -p /etc/slurm
cat > "$CONF" <<EOF
$MARK; removed when it stops
ClusterName=dfpipetest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$PORT_CTLD
SlurmdPort=$PORT_D
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$S/munge-run/munge.socket
StateSaveLocation=$S/ctld
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/affinity
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
# finished jobs stay an hour in slurmctld, so squeue can report their state
MinJobAge=3600
KillWait=5
MpiDefault=none
# no slurmdbd: the job-completion log is what sacct -c reads (cpus, states, times)
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$S/jobcomp.txt
JobAcctGatherType=jobacct_gather/linux
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$NCPU RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=60 State=UP
EOF
say "starting slurmctld and slurmd"
slurmctld || die "slurmctld did not start (see $S/log/slurmctld.log)"
STARTED+=("slurmctld:$S/slurmctld.pid")
slurmd -N localhost || die "slurmd did not start (see $S/log/slurmd.log)"
STARTED+=("slurmd:$S/slurmd.pid")
node_idle() { [[ $(sinfo -h -n localhost -o %t) == idle ]]; }
wait_for 60 "node localhost idle in sinfo" node_idle
got=$(srun -n1 -c 1 -t 1 bash -c 'echo $(nproc) $SLURM_CPUS_PER_TASK')
say "srun smoke test: -c 1 gives (cpus allowed, SLURM_CPUS_PER_TASK) = ($got)"
[[ $got == "1 1" ]] || die "srun -c 1: expected 1 cpu allowed and SLURM_CPUS_PER_TASK=1, got '$got'"

CLUSTER_S=$(( $(date +%s) - T0 ))

# --- per-job overhead of this Slurm (submission to start; SLURM_E2E_TIMING=1) --------------------
OVERHEAD="not measured (SLURM_E2E_TIMING=1 measures it)"
if [[ ${SLURM_E2E_TIMING:-0} == 1 ]]; then
  say "measuring submission-to-start of 10 one-cpu batch jobs, one at a time on the idle node"
  : > "$WORK/overhead.txt"
  for i in $(seq 1 10); do
    t=$(date +%s.%N)
    sbatch --parsable -n1 -c1 -t 1 -o /dev/null --wrap "echo $t \$(date +%s.%N) >> $WORK/overhead.txt" > /dev/null
    overhead_done() { [[ $(wc -l < "$WORK/overhead.txt") -ge $i ]] && [[ -z $(squeue -h -o %i) ]]; }
    wait_for 60 "overhead job $i" overhead_done
  done
  OVERHEAD=$(awk '{d=$2-$1; s+=d; if (d>m) m=d; if (NR==1 || d<n) n=d} END {printf "mean %.2f s, min %.2f s, max %.2f s", s/NR, n, m}' "$WORK/overhead.txt")
  say "submission to start (sbatch called to first command of the job): $OVERHEAD"
fi

# --- the study: local reference run --------------------------------------------------------------
mapfile -t TARGETS < <("$PY" "$HERE/study.py" targets)
"$PY" "$HERE/study.py" make "$WORK/local"
"$PY" "$HERE/study.py" make "$WORK/slurm"
LOCAL_PID=""
LOCAL_T=0
start_local() {   # in the background; its end time goes to local.end (it may end before it is waited for)
  LOCAL_T=$(date +%s)
  ( cd "$WORK/local" || exit 1
    rc=0
    timeout "$RUN_TIMEOUT" "${SNAKEMAKE[@]}" "${TARGETS[@]}" --profile profiles/local --cores "$NCPU" \
      > "$WORK/local.log" 2>&1 || rc=$?
    date +%s > "$WORK/local.end"
    exit $rc ) &
  LOCAL_PID=$!
}
finish_local() {
  local rc=0
  wait "$LOCAL_PID" || rc=$?
  LOCAL_PID=""
  (( rc == 0 )) || { tail -n 30 "$WORK/local.log"; die "the local run failed (exit $rc)"; }
  LOCAL_S=$(( $(cat "$WORK/local.end") - LOCAL_T ))
  # the rules declared local (all and params_stamp of workflow/rules/common.smk: localrule: True) run in
  # Snakemake's own process under Slurm too, so they are not Slurm jobs
  grep -E '^(local)?rule \w+:' "$WORK/local.log" | sed -E 's/^(local)?rule (\w+):/\2/' \
    | grep -vxE 'all|params_stamp' | sort > "$WORK/local_rules.txt"
  say "local run: $LOCAL_S s, $(wc -l < "$WORK/local_rules.txt") rule jobs"
}
if [[ ${SLURM_E2E_TIMING:-0} == 1 ]]; then
  say "local run alone (profiles/local, --cores $NCPU), for its wall time"
  LOCAL_NOTE="alone"
  start_local
  finish_local
fi

# --- the study through Slurm ---------------------------------------------------------------------
# Test-cluster settings on top of the profile: the node's cores; finished jobs read with squeue
# (no accounting database); quick first status check; logs of successful jobs kept for the checks;
# two reservoir cases a group, so the study's two cases make one group job (one cpu, the cases in
# series), the one cancelled.
SLURM_ARGS=(--profile profiles/slurm --cores "$NCPU" --jobs 4 --slurm-status-command squeue
            --slurm-init-seconds-before-status-checks 1 --slurm-keep-successful-logs --slurm-no-account
            --latency-wait 5 --group-components reservoir=2)
reservoir_running() {   # id of the running reservoir group job
  squeue -h -t RUNNING -o '%i %k' | awk '$2 ~ /reservoir/ && $2 !~ /compile_kernels/ {print $1; exit}' | grep .
}
# bg_wait: run in the background and wait, so that a signal to this script is handled at once
bg_wait() { "$@" & SNAKE_PID=$!; local rc=0; wait "$SNAKE_PID" || rc=$?; SNAKE_PID=""; return $rc; }
# run_slurm LOG RETRIES [CANCELS]: a Snakemake run through Slurm; scancel of the reservoir group job
# while it runs, CANCELS times (each retry is a new Slurm job); the ids cancelled go to CANCELLED
run_slurm() {
  local log=$1 retries=$2 cancels=${3:-0} id end
  ( cd "$WORK/slurm" && exec timeout "$RUN_TIMEOUT" "${SNAKEMAKE[@]}" "${TARGETS[@]}" "${SLURM_ARGS[@]}" --retries "$retries" ) \
    > "$log" 2>&1 &
  SNAKE_PID=$!
  CANCELLED=()
  while (( ${#CANCELLED[@]} < cancels )); do
    end=$(( $(date +%s) + 300 ))
    until id=$(reservoir_running) && [[ " ${CANCELLED[*]} " != *" $id "* ]]; do
      kill -0 "$SNAKE_PID" 2>/dev/null || { tail -n 30 "$log"; die "Snakemake ended before reservoir job $(( ${#CANCELLED[@]} + 1 )) ran"; }
      (( $(date +%s) < end )) || die "no new reservoir job was running within 300 s"
      sleep 0.3
    done
    sleep 1
    say "scancel of reservoir job $id ($(squeue -h -j "$id" -o '%k, time limit %l'))"
    scancel "$id"
    CANCELLED+=("$id")
  done
  local rc=0
  wait "$SNAKE_PID" || rc=$?
  SNAKE_PID=""
  return $rc
}
# job_stats LOG: the jobs a Snakemake run set out to do (its "Job stats" table), rule=count, all left out
job_stats() {
  awk '/^Job stats:/ {s=1; next} s && /^total/ {exit} s && NF==2 && $2 ~ /^[0-9]+$/ {print $1"="$2}' "$1" \
    | { grep -vx 'all=1' || true; } | tr '\n' ' '
}

if [[ -z $LOCAL_PID && ${SLURM_E2E_TIMING:-0} != 1 ]]; then
  say "local run (profiles/local, --cores $NCPU) in the background, beside Slurm run 1"
  LOCAL_NOTE="beside Slurm run 1"
  start_local
fi
say "Slurm run 1 (profiles/slurm, retries 1; the reservoir group job cancelled, retried, cancelled again)"
t=$(date +%s)
if run_slurm "$WORK/slurm1.log" 1 2; then
  die "Slurm run 1 succeeded although its reservoir jobs ${CANCELLED[*]} were cancelled"
fi
CANCEL1=("${CANCELLED[@]}")
RUN1_S=$(( $(date +%s) - t ))
# the first cancel is retried: the group is submitted again, as a new Slurm job
grep -q "Trying to restart job" "$WORK/slurm1.log" || die "run 1 did not retry the cancelled job ${CANCEL1[0]}"
submitted=$(grep -c "Group job reservoir" "$WORK/slurm1.log" || true)
[[ $submitted == 2 ]] || die "run 1 submitted the reservoir group $submitted times; expected 2 (the job and its retry)"
# the second, with no retry left, is reported: Snakemake's error for the group names <slurm job id>.log
grep -A1 "Error in group reservoir" "$WORK/slurm1.log" | grep -q "/${CANCEL1[1]}.log" \
  || { tail -n 40 "$WORK/slurm1.log"; die "Snakemake did not report the cancelled job ${CANCEL1[1]}"; }
say "run 1 retried job ${CANCEL1[0]}, reported job ${CANCEL1[1]} as failed and failed itself ($RUN1_S s)"
[[ -z $LOCAL_PID ]] || finish_local

say "Slurm run 2 (the rerun: it must set out to do only the cancelled group's two cases)"
t=$(date +%s)
run_slurm "$WORK/slurm2.log" 0 || { tail -n 40 "$WORK/slurm2.log"; die "Slurm run 2 failed"; }
RUN2_S=$(( $(date +%s) - t ))
todo=$(job_stats "$WORK/slurm2.log")
say "run 2 set out to do: $todo"
[[ $todo == "reservoir_case=2 " ]] || die "the rerun did $todo; expected only the cancelled group's two reservoir cases"
submitted=$(grep -c "has been submitted with SLURM jobid" "$WORK/slurm2.log" || true)
[[ $submitted == 1 ]] || die "run 2 submitted $submitted Slurm jobs; expected 1 (the missing group)"
say "run 2 finished the missing cases in one Slurm job ($RUN2_S s)"

# --- optional: a clean Slurm run of the whole study, for its wall time (SLURM_E2E_TIMING=1) --------
SLURM_S=""
if [[ ${SLURM_E2E_TIMING:-0} == 1 ]]; then
  say "Slurm run 3 (the whole study again from nothing, for the wall time)"
  "$PY" "$HERE/study.py" make "$WORK/slurm3"
  t=$(date +%s)
  bg_wait bash -c 'cd "$1" && shift && exec "$@"' _ "$WORK/slurm3" timeout "$RUN_TIMEOUT" "${SNAKEMAKE[@]}" \
    "${TARGETS[@]}" "${SLURM_ARGS[@]}" > "$WORK/slurm3.log" 2>&1 || { tail -n 40 "$WORK/slurm3.log"; die "Slurm run 3 failed"; }
  SLURM_S=$(( $(date +%s) - t ))
  say "Slurm run 3: $SLURM_S s"
fi

# --- checks --------------------------------------------------------------------------------------
t=$(date +%s)
say "checking the Slurm jobs with sacct -c"
"$PY" "$HERE/study.py" jobs "$WORK/slurm" --cores "$NCPU" --cancelled "${CANCEL1[@]}" \
  --expect-rules "$WORK/local_rules.txt" --json "$WORK/jobs.json" || die "Slurm job checks failed"
say "comparing outputs: local run against the Slurm runs"
"$PY" "$HERE/study.py" compare "$WORK/local" "$WORK/slurm" || die "Slurm outputs differ from the local run's"
if [[ -n $SLURM_S ]]; then
  "$PY" "$HERE/study.py" jobs "$WORK/slurm3" --cores "$NCPU" --expect-rules "$WORK/local_rules.txt" \
    --json "$WORK/jobs3.json" || die "Slurm job checks (run 3) failed"
  "$PY" "$HERE/study.py" compare "$WORK/local" "$WORK/slurm3" || die "Slurm outputs (run 3) differ from the local run's"
fi
# --- optional: the default study (config/config.yaml) locally and through Slurm, for the wall times
DEFAULT_ROWS=""
if [[ ${SLURM_E2E_DEFAULT_STUDY:-0} == 1 ]]; then
  "$PY" "$HERE/study.py" make-default "$WORK/default_local"
  "$PY" "$HERE/study.py" make-default "$WORK/default_slurm"
  say "default study locally (profiles/local, --cores $NCPU), load $(cut -d' ' -f1-3 /proc/loadavg)"
  t=$(date +%s)
  bg_wait bash -c 'cd "$1" && shift && exec "$@"' _ "$WORK/default_local" timeout 1800 "${SNAKEMAKE[@]}" \
    --profile profiles/local --cores "$NCPU" > "$WORK/default_local.log" 2>&1 \
    || { tail -n 40 "$WORK/default_local.log"; die "the default study failed locally"; }
  DEFAULT_LOCAL_S=$(( $(date +%s) - t ))
  say "default study locally: $DEFAULT_LOCAL_S s, load $(cut -d' ' -f1-3 /proc/loadavg)"
  # the shipped profile, with only what this cluster needs: its cores (the profile's 4 would leave
  # the runout pending for ever on 2 cpus), squeue for the states (no accounting database), no account
  say "default study through Slurm (profiles/slurm as shipped, --cores $NCPU)"
  t=$(date +%s)
  bg_wait bash -c 'cd "$1" && shift && exec "$@"' _ "$WORK/default_slurm" timeout 1800 "${SNAKEMAKE[@]}" \
    --profile profiles/slurm --cores "$NCPU" --slurm-status-command squeue --slurm-no-account \
    --slurm-keep-successful-logs > "$WORK/default_slurm.log" 2>&1 \
    || { tail -n 40 "$WORK/default_slurm.log"; die "the default study failed through Slurm"; }
  DEFAULT_SLURM_S=$(( $(date +%s) - t ))
  say "default study through Slurm: $DEFAULT_SLURM_S s, load $(cut -d' ' -f1-3 /proc/loadavg)"
  "$PY" "$HERE/study.py" compare "$WORK/default_local" "$WORK/default_slurm" \
    || die "default study: Slurm outputs differ from the local run's"
  # the surrogate fit, capture rates and report run no numba kernels: their logs state no numba threads
  "$PY" "$HERE/study.py" jobs "$WORK/default_slurm" --cores "$NCPU" --json "$WORK/jobs_default.json" \
    --without-numba surrogate_fit capture report || die "default study: Slurm job checks failed"
  DEFAULT_ROWS="| default study (config/config.yaml), local run (profiles/local, --cores $NCPU) | $DEFAULT_LOCAL_S s |
| default study through Slurm (profiles/slurm as shipped, --cores $NCPU) | $DEFAULT_SLURM_S s |"
fi
QUEUE=$("$PY" -c "import json,sys; j=json.load(open(sys.argv[1]))['jobs']; q=[x['queue_s'] for x in j]; e=[x['elapsed_s'] for x in j]; print(f'{len(j)} jobs, submit to start mean {sum(q)/len(q):.1f} s max {max(q):.0f} s (sacct, 1 s resolution), time in the job mean {sum(e)/len(e):.1f} s')" "$WORK/jobs.json")
CHECK_S=$(( $(date +%s) - t ))
say "Slurm jobs of runs 1-2: $QUEUE"
say "times: cluster up $CLUSTER_S s, local run $LOCAL_S s ($LOCAL_NOTE), Slurm run 1 $RUN1_S s, Slurm run 2 $RUN2_S s, checks $CHECK_S s"
if [[ -n ${SLURM_E2E_REPORT:-} ]]; then
  cat > "$SLURM_E2E_REPORT" <<EOF
# Slurm end-to-end test (tests/cluster/slurm_e2e.sh)

Machine: $(hostname), $NCPU cpus, $MEM_MB MB given to Slurm; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg).
Slurm $(sinfo -V | awk '{print $2}'), snakemake $("$PY" -m snakemake --version), plugin
$("$PY" -c "import importlib.metadata as m; print(m.version('snakemake-executor-plugin-slurm'))").

| quantity | value |
|---|---|
| submission to start, 10 bare sbatch jobs | $OVERHEAD |
| study, local run (profiles/local, --cores $NCPU, $LOCAL_NOTE) | $LOCAL_S s |
| study, Slurm run from nothing (profiles/slurm) | ${SLURM_S:-not run} s |
| Slurm jobs of runs 1-2 | $QUEUE |
| run 1 (reservoir group cancelled, retried, cancelled again; retries 1) | $RUN1_S s, retried job ${CANCEL1[0]}, failed and reported job ${CANCEL1[1]} |
| run 2 (rerun of the missing cases only) | $RUN2_S s |
$DEFAULT_ROWS
| whole test | $(( $(date +%s) - T0 )) s |
EOF
  say "timings written to $SLURM_E2E_REPORT"
fi
FAILED=0
