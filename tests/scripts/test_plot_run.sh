#!/bin/bash
# CTest: scripts/plot-run draws a PNG for a real (tiny) run, both from
# history.csv and via `forage-master export`, and refuses a dir without a run.
# usage: test_plot_run.sh FORAGE_MASTER SOURCE_DIR
set -euo pipefail
master=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

is_png() { [[ $(head -c 8 "$1" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]]; }

"$master" evolve "$src/tests/data/tiny_plot.textproto" --run-dir "$tmp/run" \
  --local-workers 1 > "$tmp/evolve.log" 2>&1 || { cat "$tmp/evolve.log"; exit 1; }

"$src/scripts/plot-run" "$tmp/run"
is_png "$tmp/run/run.png" || { echo "run.png is not a PNG"; exit 1; }

# Without history.csv (a run still in progress) plot-run asks forage-master.
rm "$tmp/run/history.csv"
FORAGE_MASTER=$master "$src/scripts/plot-run" "$tmp/run" --out "$tmp/exported.png"
is_png "$tmp/exported.png" || { echo "exported.png is not a PNG"; exit 1; }

# The diversity panel marks the run's own stopping threshold, not the default's.
"$master" evolve "$src/tests/data/tiny_plot.textproto" --run-dir "$tmp/run2" \
  --local-workers 1 --set ga.diversity_threshold=0.125 > "$tmp/evolve2.log" 2>&1 ||
  { cat "$tmp/evolve2.log"; exit 1; }
"$src/scripts/plot-run" "$tmp/run2" --out "$tmp/run2.svg"
grep -q "stop threshold 0.125" "$tmp/run2.svg" || { echo "run2.svg lacks the run's threshold"; exit 1; }
"$src/scripts/plot-run" "$tmp/run" --out "$tmp/run.svg"
grep -q "stop threshold 0.04" "$tmp/run.svg" || { echo "run.svg lacks the default threshold"; exit 1; }

# The box says what was exported and by what rule; the x axis reaches the
# generation limit; a run whose validation is pending calls its genome provisional.
grep -q "validated mean" "$tmp/run.svg" || { echo "run.svg lacks the validated mean"; exit 1; }
limit=$(sed -n 's/^ *generations: *\([0-9]*\).*/\1/p' "$src/tests/data/tiny_plot.textproto")
grep -q "the limit: $limit" "$tmp/run.svg" || { echo "run.svg lacks the generation limit"; exit 1; }
cp -r "$tmp/run" "$tmp/pending"
/usr/bin/python3 - "$tmp/pending/best.json" <<'PY'
import json, sys
best = json.load(open(sys.argv[1]))
best.pop("validation"); best["selected_by"] = "fitness"; best["validation_pending"] = True
json.dump(best, open(sys.argv[1], "w"))
PY
"$src/scripts/plot-run" "$tmp/pending" --out "$tmp/pending.svg"
grep -q "provisional" "$tmp/pending.svg" || { echo "pending.svg does not say provisional"; exit 1; }
if grep -q "validation winner" "$tmp/pending.svg"; then echo "pending.svg claims a winner"; exit 1; fi

# A CMA-ES run's plot shows its step size and the distribution's mean.
"$master" evolve "$src/tests/data/tiny_cma_es.textproto" --run-dir "$tmp/cma" \
  --local-workers 1 > "$tmp/evolve-cma.log" 2>&1 || { cat "$tmp/evolve-cma.log"; exit 1; }
"$src/scripts/plot-run" "$tmp/cma" --out "$tmp/cma.svg"
grep -q "CMA-ES step size" "$tmp/cma.svg" || { echo "cma.svg lacks the step size panel"; exit 1; }
grep -q "distribution's mean" "$tmp/cma.svg" || { echo "cma.svg lacks the mean's genes"; exit 1; }
grep -q "32 evaluations" "$tmp/cma.svg" || { echo "cma.svg lacks the evaluations spent"; exit 1; }

mkdir "$tmp/empty"
rc=0
"$src/scripts/plot-run" "$tmp/empty" 2> "$tmp/err" || rc=$?
[[ $rc == 2 ]] || { echo "expected exit 2 for a dir without a run, got $rc"; exit 1; }
grep -q "holds no run" "$tmp/err"
echo "plot-run test passed"
