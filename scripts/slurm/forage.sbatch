#!/bin/bash
# Runs one forage evolution on a Slurm allocation: forage-master in this batch
# shell (on the allocation's first node) and one forage-worker per node (srun).
# Resubmission-safe: resumes RUN_DIR when RUN_DIR/run.db exists. Near the time
# limit Slurm sends USR1 (below); the master stops cleanly (every evaluation is
# already in run.db) and the job requeues itself to continue. See README.md.
#
# Environment: CONFIG (needed for a new run), RUN_DIR (required), SEED (a new
# run's seed, default the config's), SWEEP (a job array: line SLURM_ARRAY_TASK_ID
# of this file is "CONFIG RUN_DIR [SEED]"), PORT (default derived from the job
# id), FORAGE_BIN (default: forage-master on PATH, else build/bin of the submit
# directory), THREADS (worker threads, default the CPUs Slurm gave each node),
# MASTER_ADDR (default: this node's address), KEYS (a CURVE key directory on a
# file system every node sees, default forage-keys in the submit directory,
# made with `forage-master keygen` on first use; KEYS=none runs without
# authentication, --insecure), DRY_RUN=1 (print the commands).
# See scripts/slurm/README.md.
#
#SBATCH --job-name=forage
#SBATCH --ntasks-per-node=1
#SBATCH --requeue
#SBATCH --signal=B:USR1@120
#SBATCH --open-mode=append
#SBATCH --output=forage-%j.out
# No -e: exit statuses are handled below (the master's decides the requeue).
set -uo pipefail
# --help: print the comment above and do nothing else.
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  sed -n '2,/^[^#]/{/^#/{/^#SBATCH/d;s/^# \{0,1\}//p}}' "$0"
  exit 0
fi

die() { echo "forage.sbatch: $*" >&2; exit 2; }
show() { printf '+'; printf ' %q' "$@"; printf '\n'; }

cd "${SLURM_SUBMIT_DIR:-.}" || die "cannot cd to ${SLURM_SUBMIT_DIR}"

# A job array over settings x seeds: each task takes its line of SWEEP.
if [[ -n ${SWEEP:-} ]]; then
  [[ -n ${SLURM_ARRAY_TASK_ID:-} ]] || die "SWEEP needs a job array (sbatch --array=0-N)"
  [[ -r $SWEEP ]] || die "cannot read SWEEP file $SWEEP"
  line=$(grep -v '^[[:space:]]*\(#\|$\)' "$SWEEP" | sed -n "$((SLURM_ARRAY_TASK_ID + 1))p")
  [[ -n $line ]] || die "$SWEEP has no line for array task $SLURM_ARRAY_TASK_ID"
  read -r CONFIG RUN_DIR SEED _ <<<"$line"
fi
[[ -n ${RUN_DIR:-} ]] || die "set RUN_DIR (sbatch --export=ALL,RUN_DIR=...,CONFIG=...)"

# Slurm runs a copy of this script from its spool directory, so the binaries
# are looked for on PATH (an installed forage) and then under the submit directory.
if [[ -z ${FORAGE_BIN:-} ]]; then
  if command -v forage-master > /dev/null && command -v forage-worker > /dev/null; then
    FORAGE_BIN=$(dirname "$(command -v forage-master)")
  else
    FORAGE_BIN=build/bin
  fi
fi
if [[ ${DRY_RUN:-0} != 1 ]]; then
  for tool in forage-master forage-worker; do
    [[ -x $FORAGE_BIN/$tool ]] ||
      die "no $tool in $FORAGE_BIN (from $(pwd)): build forage (cmake --build build), install it on PATH, or set FORAGE_BIN"
  done
fi
nodes=${SLURM_JOB_NUM_NODES:-1}
# Worker threads: what Slurm gave each task (--cpus-per-task), else the CPUs of
# the node in the allocation, else all of the node's cores (0).
threads=${THREADS:-${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-0}}}
# Two forage jobs sharing a node must not fight over one port.
PORT=${PORT:-$((20000 + ${SLURM_JOB_ID:-0} % 20000))}

# Workers on other nodes connect to the master, so it must bind an address
# they can reach: this node's (the batch shell runs on the first node).
# Debian-style /etc/hosts maps the hostname to 127.0.1.1; then take the first
# configured non-loopback address (hostname -I).
if [[ -z ${MASTER_ADDR:-} ]]; then
  MASTER_ADDR=$(getent ahostsv4 "$(hostname)" | awk 'NR == 1 { print $1 }')
  if [[ -z $MASTER_ADDR || $MASTER_ADDR == 127.* ]]; then
    MASTER_ADDR=$(hostname -I 2>/dev/null | awk '{ print $1 }')
  fi
  MASTER_ADDR=${MASTER_ADDR:-127.0.0.1}
fi
if [[ $MASTER_ADDR == 127.* && $nodes -gt 1 ]]; then
  die "$(hostname) resolves to $MASTER_ADDR (loopback); set MASTER_ADDR to an address the other nodes reach"
fi
endpoint=tcp://$MASTER_ADDR:$PORT

if [[ -f $RUN_DIR/run.db ]]; then
  master=("$FORAGE_BIN/forage-master" resume "$RUN_DIR")
else
  [[ -n ${CONFIG:-} ]] || die "$RUN_DIR/run.db does not exist; set CONFIG to start a new run"
  master=("$FORAGE_BIN/forage-master" evolve "$CONFIG" --run-dir "$RUN_DIR")
  [[ -n ${SEED:-} ]] && master+=(--seed "$SEED")
fi
# Only workers holding the keys may join: one key directory for every job
# of this submit directory (array tasks included), on the shared file system.
KEYS=${KEYS:-forage-keys}
if [[ $KEYS == none ]]; then
  security=(--insecure)
  worker_security=()
else
  security=(--keys "$KEYS")
  worker_security=(--keys "$KEYS")
fi
master+=(--bind "$endpoint" --local-workers 0 "${security[@]}")
workers=(srun --nodes="$nodes" --ntasks="$nodes" --ntasks-per-node=1)
[[ $threads != 0 ]] && workers+=(--cpus-per-task="$threads")
workers+=(--kill-on-bad-exit=0
          "$FORAGE_BIN/forage-worker" --connect "$endpoint" --threads "$threads" --exit-when-done
          "${worker_security[@]}")

show "${master[@]}"  # in the job log, too
show "${workers[@]}"
[[ ${DRY_RUN:-0} == 1 ]] && exit 0

if [[ $KEYS != none && ! -f $KEYS/authorized_workers ]]; then
  # Array tasks may race to make it: one wins, the others wait for its files.
  "$FORAGE_BIN/forage-master" keygen "$KEYS" > /dev/null 2>&1 || true
  for _ in $(seq 50); do [[ -f $KEYS/authorized_workers ]] && break; sleep 0.2; done
  [[ -f $KEYS/authorized_workers ]] || die "cannot make the key directory $KEYS"
fi

# USR1 = time is nearly up: stop the master and requeue. TERM (scancel) = stop,
# no requeue. The traps run while this shell waits, because the master runs in
# the background (a foreground command would delay them until it exits).
requeue=0 trapped=0 master_pid=
# shellcheck disable=SC2317  # called from the traps
stop_master() { trapped=1; [[ -n $master_pid ]] && kill "-$1" "$master_pid" 2>/dev/null; }
trap 'echo "forage.sbatch: time limit near, checkpointing"; requeue=1; stop_master USR1' USR1
trap 'stop_master TERM' TERM

"${master[@]}" &
master_pid=$!
"${workers[@]}" &
workers_pid=$!

# A trapped signal makes wait return early (status > 128) with the master still
# running: wait again until the master's own exit status comes back.
while :; do
  trapped=0
  wait "$master_pid"
  rc=$?
  [[ $trapped == 1 ]] || break
done

# Workers leave on the master's goodbye; end the step if some do not.
for _ in 1 2 3 4 5 6 7 8 9 10; do
  kill -0 "$workers_pid" 2>/dev/null || break
  sleep 1
done
kill -TERM "$workers_pid" 2>/dev/null
wait "$workers_pid" 2>/dev/null

# The master exits 0 once the run is finished, so a late USR1 does not requeue.
if [[ $requeue == 1 && $rc != 0 ]]; then
  echo "forage.sbatch: master stopped (exit $rc); requeueing job ${SLURM_JOB_ID:-?} to resume $RUN_DIR"
  if ! scontrol requeue "${SLURM_JOB_ID:?}"; then
    echo "forage.sbatch: scontrol requeue ${SLURM_JOB_ID} failed; every finished evaluation is" \
      "in $RUN_DIR/run.db: submit the same sbatch command again to resume it" >&2
    exit 1
  fi
  exit 0
fi
exit "$rc"
