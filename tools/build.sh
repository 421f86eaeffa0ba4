#!/usr/bin/env bash
# tools/build.sh [TARGET...]: installs what is missing (Debian packages, as root), configures
# Stabilis in build/ (Release) and builds the TARGETs, or everything when none is named.
#   tools/build.sh stabilis    the CLI and the library it links (README's first command)
#   tools/build.sh             everything: tests, benchmarks, examples, the Python package
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
