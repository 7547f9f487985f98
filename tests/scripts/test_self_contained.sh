#!/bin/bash
# CTest: the repository stands on its own. No tracked text file may cite a
# document that is not in the repository ("SPEC.md", "SPEC §N", "DESIGN.md",
# "notes §N", "../shared/...") or name a directory of one developer's machine
# (an absolute path under /work/, /home/, /Users/ or /root/ anywhere, or under
# /tmp/ in docs/ and configs/). The model and the GA are described in
# docs/model.md and docs/ga.md; point there instead.
#
# The files are those `git ls-files` lists; outside a git checkout (e.g. an
# unpacked source archive), every file under SOURCE_DIR except build and run
# directories. Binary files are skipped. Prints each offending file:line and
# exits 1 if there is any, 0 otherwise.
# usage: test_self_contained.sh SOURCE_DIR
set -euo pipefail
if [[ $# -ne 1 || $1 == -h || $1 == --help ]]; then
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -eq 1 ]] && exit 0 || exit 2
fi
cd "$1"
export LC_ALL=C
self=tests/scripts/test_self_contained.sh

files=()
if command -v git > /dev/null && git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -d '' files < <(git ls-files -z)
fi
if [[ ${#files[@]} -eq 0 ]]; then  # not a checkout (or an untracked copy inside one)
  mapfile -d '' files < <(find . -type d \( -name .git -o -name 'build*' -o -name out \
    -o -name runs -o -name __pycache__ \) -prune -o -type f -print0 | sed -z 's|^\./||')
fi
scan=()
for f in "${files[@]}"; do
  [[ $f != "$self" && -f $f && ! -L $f ]] && scan+=("$f")
done
[[ ${#scan[@]} -gt 0 ]] || { echo "FAIL: no files to scan in $1"; exit 1; }

# A path after a letter, digit or URL character is part of a URL, not a machine's path.
machine='(^|[^A-Za-z0-9._~%-])/(work|home|Users|root)/'
status=0
found=$(grep -I -n -H -E -e 'SPEC\.md|SPEC §|DESIGN\.md|notes §|\.\./shared' -e "$machine" \
  -- "${scan[@]}") || status=$?
[[ $status -le 1 ]] || { echo "FAIL: grep failed ($status)"; exit 1; }

docs=()
for f in "${scan[@]}"; do
  [[ $f == docs/* || $f == configs/* ]] && docs+=("$f")
done
if [[ ${#docs[@]} -gt 0 ]]; then
  status=0
  tmp_found=$(grep -I -n -H -E -e '(^|[^A-Za-z0-9._~%-])/tmp/' -- "${docs[@]}") || status=$?
  [[ $status -le 1 ]] || { echo "FAIL: grep failed ($status)"; exit 1; }
  found=$(printf '%s\n%s' "$found" "$tmp_found" | sed '/^$/d')
fi

if [[ -n $found ]]; then
  echo "FAIL: these lines cite documents outside the repository or a machine's own paths"
  echo "(describe the fact, or point to docs/model.md, docs/ga.md, docs/config.md, README.md):"
  printf '%s\n' "$found" | cut -c1-200
  exit 1
fi
echo "ok: ${#scan[@]} files cite nothing outside the repository"
