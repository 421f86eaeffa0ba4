#!/usr/bin/env bash
# Installs the Debian 12 packages Stabilis needs to build and test. Idempotent; run as root.
# Only apt-get is used: nothing is fetched from anywhere else.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libopenblas-dev liblapacke-dev
  libginac-dev libcln-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libceres-dev coinor-libipopt-dev libnlopt-cxx-dev
  libsuitesparse-dev libsundials-dev libboost-dev libflint-arb-dev libdsdp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libssl-dev gnuplot-nox
  # the Python package (python/) and its tests; scipy only for the comparisons and benchmarks,
  # nbclient + ipykernel + matplotlib to execute examples/fuel_cell.ipynb headless
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-scipy
  python3-matplotlib python3-nbclient python3-nbformat python3-ipykernel
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages (${missing[*]}); run this script as root" >&2
  exit 1
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
