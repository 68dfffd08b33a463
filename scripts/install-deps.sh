#!/usr/bin/env bash
# Installs, with apt-get, exactly the Debian packages icedrill needs that are missing.
# Safe to run twice; needs root (or sudo). Set ICEDRILL_PEERS=0 to skip the peer codes
# (LIGGGHTS, statsmodels) that only the benchmarks and reference generators use.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgsl-dev libhdf5-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libomp-dev
  openmpi-bin libopenmpi-dev
  gnuplot-nox
)
if [ "${ICEDRILL_PEERS:-1}" != "0" ]; then
  packages+=(liggghts python3-statsmodels hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
