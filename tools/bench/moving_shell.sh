#!/usr/bin/env bash
# The shell decrease proof in the moving form (about x_e(p)) against the width of the parameter
# ranges: problems/manipulator_robust.yaml with its six masses and inertias at TOLERANCE % (default
# 5 10 20; the bundled spec has 20), each through bench_decrease with the Jacobian condition's
# default budget of 1500: the shell's level, its share of the falsification level, the designer's
# and the verifier's sub-boxes and seconds at shell budgets of 1000 to 64000 per level.
# Usage: tools/bench/moving_shell.sh [BUILD_DIR] [TOLERANCE ...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"
shift || true
tolerances=("$@")
[ ${#tolerances[@]} -gt 0 ] || tolerances=(5 10 20)
bin="$build/bin/bench_decrease"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${tolerances[@]}"; do
  spec="$scratch/manipulator_robust_$t.yaml"
  sed "s/tolerance: 20%/tolerance: $t%/" "$here/problems/manipulator_robust.yaml" > "$spec"
  echo "== masses and inertias at +-$t %"
  "$bin" "$spec" 1500
  echo
done
