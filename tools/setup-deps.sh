#!/usr/bin/env bash
# Installs the Debian 12 packages lode needs, only those missing (idempotent, fast when
# everything is there). Used by run-demo.sh and run-tests.sh; run as root (or with sudo).
#   tools/setup-deps.sh [EXTRA_PACKAGE ...]   also installs the extra packages (setup-fuzz-deps.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config
  libeigen3-dev libceres-dev libnlopt-cxx-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libxxhash-dev libboost-dev
  gfortran libopenmpi-dev openmpi-bin
  python3-matplotlib python3-numpy
  python3-dev pybind11-dev python3-pybind11 python3-pytest
  clang-tidy  # ctest label naming (tests/naming, tools/check-naming.sh); Debian 12: clang-tidy 14,
              # which depends on clang-tools-14 (clang-query, for the C-ABI names)
)
if [[ "${LODE_WITH_LAMMPS:-0}" == 1 ]]; then PACKAGES+=(lammps); fi
PACKAGES+=("$@")

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "lode setup: installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
