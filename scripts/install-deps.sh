#!/usr/bin/env bash
# Installs every Debian package that femdem's build, tests, demo and plots use.
# Idempotent: only missing packages are installed. Run as root on Debian 12.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libhdf5-dev hdf5-tools libgmsh-dev gmsh libmetis-dev libyaml-cpp-dev catch2
  libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-matplotlib python3-h5py
  # libFuzzer for the fuzz targets of make test-fuzz (docs/robustness.md)
  clang libclang-rt-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages and not root; run as root: apt-get install ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
