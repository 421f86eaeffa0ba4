#!/usr/bin/env bash
# Stabilis' shifted Stein solver against scipy and GNU Octave/SLICOT on the same matrices.
#   tools/bench/stein_vs_scipy.sh [--with-octave] [BUILD_DIR] [-- extra args of stein_vs_scipy.py]
# Installs Debian's python3-scipy (and with --with-octave: octave, octave-control) through apt-get
# when missing and run as root. Builds nothing: BUILD_DIR (default build) must hold bin/bench_stein.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/vs_scipy.sh"
run_vs_scipy stein_vs_scipy "$@"
