#!/bin/bash
# CTest: every C++ source is formatted with the repository's .clang-format
# (clang-format from scripts/install-deps); lists the files that are not.
# usage: test_format.sh SOURCE_DIR
set -euo pipefail
src=$1
cd "$src"
if ! command -v clang-format >/dev/null; then
  echo "no clang-format on PATH (scripts/install-deps installs it): skipped"
  exit 77
fi
mapfile -t files < <(find master worker sim_core proto common python tests -name '*.cpp' -o -name '*.h' | sort)
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "not formatted (run clang-format -i on them):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "format check: ${#files[@]} files formatted"
