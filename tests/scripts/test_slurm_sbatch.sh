#!/bin/bash
# CTest: scripts/slurm/forage.sbatch without Slurm.
#  1. DRY_RUN=1 with fake SLURM_* variables: evolve for a new RUN_DIR, resume
#     once RUN_DIR/run.db exists, the bind/connect endpoint, refusals.
#  2. With FORAGE_BIN: a real one-node run where fake srun/scontrol stand in
#     for Slurm; USR1 to the batch shell (what --signal=B:USR1 does) must stop
#     the master and requeue, and running the script again must resume and finish.
# usage: test_slurm_sbatch.sh SOURCE_DIR [FORAGE_BIN]
set -euo pipefail
src=$1 bin=${2:-}
sbatch=$src/scripts/slurm/forage.sbatch
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

dry() {  # runs the script in DRY_RUN mode as a 4-node, 32-cpu job
  env DRY_RUN=1 SLURM_JOB_ID=1234 SLURM_JOB_NUM_NODES=4 SLURM_CPUS_PER_TASK=32 \
    SLURM_SUBMIT_DIR="$tmp" FORAGE_BIN=/opt/forage/bin MASTER_ADDR=10.1.2.3 "$@" \
    bash "$sbatch"
}

out=$(dry RUN_DIR=runs/a CONFIG=cfg.textproto)
echo "$out"
grep -qx '+ /opt/forage/bin/forage-master evolve cfg.textproto --run-dir runs/a --bind tcp://10.1.2.3:21234 --local-workers 0 --keys forage-keys' <<<"$out" \
  || fail "new run: expected evolve"
grep -q '^+ srun .*--nodes=4 --ntasks=4 --ntasks-per-node=1 --cpus-per-task=32 .*/opt/forage/bin/forage-worker --connect tcp://10.1.2.3:21234 --threads 32 --exit-when-done --keys forage-keys' <<<"$out" \
  || fail "workers: expected one per node with 32 threads"

mkdir -p "$tmp/runs/a" && touch "$tmp/runs/a/run.db"
out=$(dry RUN_DIR=runs/a CONFIG=cfg.textproto PORT=5555)
echo "$out"
grep -qx '+ /opt/forage/bin/forage-master resume runs/a --bind tcp://10.1.2.3:5555 --local-workers 0 --keys forage-keys' <<<"$out" \
  || fail "existing run: expected resume"
dry RUN_DIR=runs/a > /dev/null || fail "resume must not need CONFIG"

expect_refusal() {
  local rc=0
  dry "$@" > /dev/null 2>&1 || rc=$?
  [[ $rc == 2 ]] || fail "expected exit 2 for: $*; got $rc"
}
expect_refusal RUN_DIR=runs/new            # a new run without CONFIG
expect_refusal CONFIG=cfg.textproto        # no RUN_DIR
expect_refusal RUN_DIR=runs/a MASTER_ADDR=127.0.0.1  # loopback, 4 nodes

# Threads: --cpus-per-task when given, else the node's CPUs in the allocation,
# else all cores (0, and no --cpus-per-task for srun).
out=$(dry RUN_DIR=runs/b CONFIG=cfg.textproto SLURM_CPUS_PER_TASK= SLURM_CPUS_ON_NODE=16)
grep -q -- '--cpus-per-task=16 .*--threads 16 ' <<<"$out" || fail "threads from SLURM_CPUS_ON_NODE"
out=$(dry RUN_DIR=runs/b CONFIG=cfg.textproto SLURM_CPUS_PER_TASK= SLURM_CPUS_ON_NODE=)
grep -q -- '--threads 0 ' <<<"$out" || fail "threads 0 without Slurm's CPU counts"
if grep -q -- '--cpus-per-task' <<<"$out"; then fail "no --cpus-per-task without a count"; fi

# A job array: task 1 takes the second (non-comment) line of SWEEP.
printf '# config run_dir seed\nc0.textproto runs/s0 10\n\nc1.textproto runs/s1 11\n' > "$tmp/sweep.txt"
out=$(dry SWEEP=sweep.txt SLURM_ARRAY_TASK_ID=1)
grep -qx '+ /opt/forage/bin/forage-master evolve c1.textproto --run-dir runs/s1 --seed 11 --bind tcp://10.1.2.3:21234 --local-workers 0 --keys forage-keys' <<<"$out" \
  || fail "sweep: expected the second line's config, run dir and seed"
expect_refusal SWEEP=sweep.txt SLURM_ARRAY_TASK_ID=5  # no such line
expect_refusal SWEEP=sweep.txt                        # not an array job
# The paper's sweep ships and names existing configs.
while read -r config _; do
  [[ -f $src/$config ]] || fail "scripts/slurm/paper-sweep.txt names a missing $config"
done < <(grep -v '^[[:space:]]*\(#\|$\)' "$src/scripts/slurm/paper-sweep.txt")

# Missing binaries: a clear refusal, not a shell's exit 127.
rc=0
err=$(env SLURM_SUBMIT_DIR="$tmp" FORAGE_BIN="$tmp/nowhere" RUN_DIR=runs/a bash "$sbatch" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "missing binaries: expected exit 2, got $rc"
grep -q "no forage-master in $tmp/nowhere" <<<"$err" || fail "missing binaries: message: $err"
echo "dry-run checks passed"

[[ -n $bin ]] || exit 0

# Fake Slurm: srun runs its command here (slowed down, so that there is time
# to interrupt the evolution), scontrol records what it was asked.
mkdir "$tmp/fake"
cat > "$tmp/fake/srun" <<'EOF'
#!/bin/bash
while [[ $# -gt 0 && $1 == -* ]]; do shift; done
exec "$@" --task-delay-ms 150
EOF
cat > "$tmp/fake/scontrol" <<EOF
#!/bin/bash
echo "\$*" >> "$tmp/scontrol.log"
EOF
chmod +x "$tmp/fake/srun" "$tmp/fake/scontrol"
cat > "$tmp/cfg.textproto" <<'EOF'
algorithm: MPFA
robots: 4
targets: 32
length_seconds: 30
seed: 5
ga { population: 4 generations: 5 trials: 1 }
EOF

# exec: run in the background (a subshell), $! is then the batch shell itself,
# which is what Slurm signals; in the foreground call it as (job).
# job [JOB_ID PORT_BASE RUN_DIR]: one job of the batch script, as Slurm runs it.
job() {
  local id=${1:-4242} base=${2:-30000} run=${3:-run}
  exec env PATH="$tmp/fake:$PATH" SLURM_JOB_ID="$id" SLURM_JOB_NUM_NODES=1 SLURM_CPUS_PER_TASK=1 \
    SLURM_SUBMIT_DIR="$tmp" FORAGE_BIN="$bin" MASTER_ADDR=127.0.0.1 \
    PORT=$((base + $$ % 20000)) RUN_DIR="$run" CONFIG=cfg.textproto bash "$sbatch"
}
# usr1_after_generation_0 PID LOG: once the job of PID has finished a generation
# (watching its progress line, not `forage-master status`: opening run.db while
# the master creates it can make the master's setup fail with "database is
# locked"), sends it Slurm's warning signal; then waits for it and sets rc.
usr1_after_generation_0() {
  local pid=$1 log=$2
  for _ in $(seq 300); do
    grep -q '^generation *0/' "$log" && break
    sleep 0.1
  done
  grep -q '^generation *0/' "$log" || { cat "$log"; fail "no generation finished ($log)"; }
  kill -USR1 "$pid"
  rc=0
  wait "$pid" || rc=$?
  cat "$log"
}
generations_done() {
  "$bin/forage-master" status "$tmp/run" 2>/dev/null | awk '/^ +[0-9]+ / { n++ } END { print n + 0 }'
}

job > "$tmp/job1.log" 2>&1 &
usr1_after_generation_0 $! "$tmp/job1.log"
[[ $rc == 0 ]] || fail "job exited $rc after USR1"
grep -q "^+ .*/forage-master evolve cfg.textproto --run-dir run " "$tmp/job1.log" || fail "first job should evolve"
[[ -f $tmp/forage-keys/authorized_workers && -f $tmp/forage-keys/worker.key_secret ]] \
  || fail "the first job should have made the shared key directory"
[[ $(cat "$tmp/scontrol.log") == "requeue 4242" ]] || fail "expected scontrol requeue 4242"
# Read whole, then searched: `status | grep -q` under pipefail fails when grep
# leaves before status has written its last line.
state=$("$bin/forage-master" status "$tmp/run")
grep -q "in progress" <<<"$state" || fail "run should be unfinished"
before=$(generations_done)

(job) > "$tmp/job2.log" 2>&1 || { cat "$tmp/job2.log"; fail "resumed job failed"; }
cat "$tmp/job2.log"
grep -q "^+ .*/forage-master resume run " "$tmp/job2.log" || fail "second job should resume"
state=$("$bin/forage-master" status "$tmp/run")
grep -q "^finished" <<<"$state" || fail "resumed run did not finish"
after=$(generations_done)
[[ $after -gt $before ]] || fail "no generation added on resume ($before -> $after)"
[[ $(wc -l < "$tmp/scontrol.log") == 1 ]] || fail "a finished run must not requeue"
echo "signal/requeue/resume checks passed ($before generations, then $after)"

# A requeue that Slurm refuses must fail the job (not end it COMPLETED with the
# run unfinished) and say how to continue.
printf '#!/bin/bash\necho "scontrol: error: Requeue not allowed" >&2\nexit 1\n' > "$tmp/fake/scontrol"
job 4343 31000 run3 > "$tmp/job3.log" 2>&1 &
usr1_after_generation_0 $! "$tmp/job3.log"
[[ $rc == 1 ]] || fail "a failed requeue must exit 1, got $rc"
grep -q "scontrol requeue 4343 failed.*submit the same sbatch command again" "$tmp/job3.log" \
  || fail "a failed requeue must say how to continue"
echo "failed-requeue check passed"
