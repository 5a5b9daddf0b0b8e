#!/bin/bash
# install_and_consume.sh BUILD CONSUMER_SRC WORK CMAKE CXX
# Installs BUILD into WORK/prefix, checks the installed layout, then builds CONSUMER_SRC in
# WORK/consumer-build with only CMAKE_PREFIX_PATH pointing at the prefix, and runs it.
set -euo pipefail
build=$1 consumer=$2 work=$3 cmake=$4 cxx=$5
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/femdem/dem/rev.hpp include/femdem/fem/solver.hpp \
         include/femdem/couple/biaxial.hpp lib/cmake/femdem/femdemConfig.cmake \
         lib/cmake/femdem/femdemConfigVersion.cmake lib/cmake/femdem/femdemTargets.cmake \
         bin/femdem bin/fem-run bin/dem-run; do
  # GNUInstallDirs may pick lib64 on some systems.
  g=${f/#lib\//}
  if [ ! -e "$prefix/$f" ] && [ ! -e "$prefix/lib64/$g" ]; then
    echo "install: $prefix/$f is missing"
    exit 1
  fi
done
echo "installed layout ok under $prefix"
# No path into the source or build tree may leak into the exported targets.
src_root=$(cd "$consumer/../../.." && pwd)
if grep -rl -e "$src_root/lib" -e "$build" "$prefix"/lib*/cmake/femdem/; then
  echo "install: the exported targets refer to the source or build tree"
  exit 1
fi
# The exported libraries carry C++20 (a consumer sets no standard) and the config finds the
# packages their headers and link lines need.
targets=$(ls "$prefix"/lib*/cmake/femdem/femdemTargets.cmake)
for lib in dem fem couple; do
  if ! sed -n "/^set_target_properties(femdem::$lib /,/^)/p" "$targets" |
      grep -q 'INTERFACE_COMPILE_FEATURES "[^"]*cxx_std_20'; then
    echo "install: femdem::$lib in $targets does not carry cxx_std_20"
    exit 1
  fi
done
config=$(ls "$prefix"/lib*/cmake/femdem/femdemConfig.cmake)
for dep in Eigen3 yaml-cpp Threads; do
  if ! grep -q "^find_dependency($dep\b" "$config"; then
    echo "install: $config does not find_dependency($dep)"
    exit 1
  fi
done
echo "exported targets carry cxx_std_20; config finds Eigen3, yaml-cpp, Threads"
# On a failure, the end of the log says why (the compiler's error, for a missing standard).
run_logged() {
  local log=$1
  shift
  if ! "$@" > "$log" 2>&1; then
    tail -n 30 "$log"
    echo "install: failed: $* (log: $log)"
    exit 1
  fi
}
run_logged "$work/consumer-configure.log" "$cmake" -S "$consumer" -B "$work/consumer-build" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release
run_logged "$work/consumer-build.log" "$cmake" --build "$work/consumer-build" -j2
"$work/consumer-build/consumer"
