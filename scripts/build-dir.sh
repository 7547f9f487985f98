# Sourced by scripts/demo and scripts/test: prepare_build_dir DIR removes DIR
# when its CMake cache was made for another source tree (a copied or moved
# checkout), which CMake would otherwise refuse to reuse.
prepare_build_dir() {
  local dir=$1
  if [ -f "$dir/CMakeCache.txt" ] &&
     ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$(pwd -P)" "$dir/CMakeCache.txt"; then
    echo "$(basename "$0"): $dir was configured for another checkout; building it afresh"
    rm -rf "$dir"
  fi
}
