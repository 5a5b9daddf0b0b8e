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
"$cmake" -S "$consumer" -B "$work/consumer-build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release > "$work/consumer-configure.log"
"$cmake" --build "$work/consumer-build" > "$work/consumer-build.log"
"$work/consumer-build/consumer"
