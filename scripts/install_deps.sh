#!/usr/bin/env bash
# Installs vdwsph's build and run dependencies (Debian 12 packages) when any is missing.
# Safe to run repeatedly: it does nothing when everything is present.
set -euo pipefail

packages=(
  build-essential cmake
  libsundials-dev libeigen3-dev libhdf5-dev hdf5-tools libboost-test-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  gnuplot-nox python3
  pybind11-dev python3-dev python3-numpy python3-h5py python3-scipy python3-matplotlib
  libopenmpi-dev openmpi-bin # the MPI build (-DVDWSPH_MPI=ON, docs/mpi.md); libsundials-dev pulls them in
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install_deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install_deps: missing packages (${missing[*]}) and not root; install them with apt-get" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
