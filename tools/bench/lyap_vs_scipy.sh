#!/usr/bin/env bash
# Stabilis' shifted Lyapunov solver against scipy and GNU Octave/SLICOT on the same matrices.
#   tools/bench/lyap_vs_scipy.sh [--with-octave] [BUILD_DIR] [-- extra args of lyap_vs_scipy.py]
# Installs Debian's python3-scipy (and with --with-octave: octave, octave-control) through apt-get
# when missing and run as root. Builds nothing: BUILD_DIR (default build) must hold bin/bench_lyap
# and, for the process comparison, bin/stabilis.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/vs_scipy.sh"
run_vs_scipy lyap_vs_scipy "$@"
