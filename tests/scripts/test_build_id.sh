#!/bin/bash
# CTest: cmake/build_id.cmake gives an id that follows the result-bearing code.
# A changed source, a new source or another build setting gives a new id; a
# change outside those folders (docs) keeps it; an unchanged tree leaves the
# header untouched (so nothing recompiles).
# usage: test_build_id.sh SOURCE_DIR [CMAKE]
set -euo pipefail
script=$1/cmake/build_id.cmake
cmake=${2:-cmake}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tree=$tmp/tree
mkdir -p "$tree/sim_core/src" "$tree/master" "$tree/docs"
echo 'int f() { return 1; }' > "$tree/sim_core/src/a.cpp"
echo 'project(x)' > "$tree/CMakeLists.txt"
echo 'notes' > "$tree/docs/notes.md"

settings="Release|GNU-12|sanitize=OFF"
id() {  # prints the id the script writes for the tree as it is now
  "$cmake" -DSOURCE_DIR="$tree" -DOUTPUT="$tmp/id.h" -DVERSION=1.2.3 -DBUILD_TYPE=Release \
    -DSETTINGS="$settings" -P "$script" > /dev/null
  sed -n 's/^#define FORAGE_BUILD_ID "\(.*\)"$/\1/p' "$tmp/id.h"
}
fail() { echo "FAIL: $*"; exit 1; }

first=$(id)
[[ $first =~ ^1\.2\.3-[0-9a-f]{12}-Release$ ]] || fail "malformed id '$first'"

touch -d '2000-01-01' "$tmp/id.h"
[[ $(id) == "$first" ]] || fail "the id changed for an unchanged tree"
[[ $(stat -c %Y "$tmp/id.h") == $(date -d '2000-01-01' +%s) ]] ||
  fail "the header was rewritten although the id did not change"

echo 'changed docs' > "$tree/docs/notes.md"
[[ $(id) == "$first" ]] || fail "a docs change changed the id"

echo 'int f() { return 2; }' > "$tree/sim_core/src/a.cpp"
edited=$(id)
[[ $edited != "$first" ]] || fail "an edited source kept the id"

echo '// new' > "$tree/master/b.h"
added=$(id)
[[ $added != "$edited" ]] || fail "a new header kept the id"

settings="Release|GNU-12|sanitize=ON"
[[ $(id) != "$added" ]] || fail "another build setting kept the id"
echo "build id follows the code: ok"
