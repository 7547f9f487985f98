#!/bin/bash
# CTest: `cmake --install` into a fresh prefix gives a working forage: the
# installed forage-master evolves the installed demo config with the installed workers,
# forage-plot-run draws it (without history.csv too, through the installed
# forage-master), and the man pages, bash completions, Slurm launcher, configs
# and docs are in place.
# usage: test_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; exit 1; }
for f in bin/forage-master bin/forage-worker bin/forage-sim bin/forage-plot-run \
         share/man/man1/forage-master.1 share/bash-completion/completions/forage-sim \
         share/forage/genes.json share/forage/python/forage_genes.py \
         share/forage/slurm/forage.sbatch share/forage/configs/demo.textproto \
         share/doc/forage/README.md; do
  [[ -e $prefix/$f ]] || { echo "not installed: $f"; exit 1; }
done

# The demo, run from another directory with nothing but the prefix: its
# installed config, shortened with --set so that a sanitizer build stays quick.
cd "$tmp"
env -u FORAGE_WORKER -u FORAGE_MASTER "$prefix/bin/forage-master" evolve \
  "$prefix/share/forage/configs/demo.textproto" --run-dir "$tmp/run" --local-workers 1 \
  --set ga.population=4 --set ga.generations=1 --set ga.trials=1 --set length_seconds=60 \
  > "$tmp/evolve.log" 2>&1 || { cat "$tmp/evolve.log"; exit 1; }
grep -q '"config_name"' "$tmp/run/best.json" || { echo "best.json lacks its provenance"; exit 1; }
[[ -s $tmp/run/best.json ]] || { echo "no best.json"; exit 1; }
"$prefix/bin/forage-plot-run" "$tmp/run"
rm "$tmp/run/history.csv"
env -u FORAGE_MASTER "$prefix/bin/forage-plot-run" "$tmp/run" --out "$tmp/again.png"
[[ -s $tmp/again.png ]] || { echo "forage-plot-run drew nothing"; exit 1; }
# The completion script loads in bash and completes a command.
bash -c ". '$prefix/share/bash-completion/completions/forage-master'
  COMP_WORDS=(forage-master evo); COMP_CWORD=1; _forage_master
  [[ \${COMPREPLY[*]} == evolve ]]" || { echo "bash completion does not complete 'evo'"; exit 1; }
# The Python module, where the build made one: installed with the run-store
# reader where Debian's python3 looks under the prefix, and both work there.
if compgen -G "$build/python/forage*.so" > /dev/null; then
  site=$(echo "$prefix"/lib/python3.*/dist-packages)
  for f in forage_run.py forage_genes.py; do
    [[ -e $site/$f ]] || { echo "not installed: $site/$f"; exit 1; }
  done
  compgen -G "$site/forage*.so" > /dev/null || { echo "the module is not installed in $site"; exit 1; }
  PYTHONPATH=$site /usr/bin/python3 -c "
import forage, forage_run
config = forage.load_config('$prefix/share/forage/configs/demo.textproto', set={'robots': 2, 'length_seconds': 10})
assert forage.evaluate(config, [dict(zip(forage.GENE_NAMES, [g['default'] for g in forage.GENES]))], trials=1).shape == (1, 1)
assert len(forage_run.generations('$tmp/run')) == 2
" || { echo "the installed Python module or forage_run.py does not work"; exit 1; }
fi
echo "install test passed"
