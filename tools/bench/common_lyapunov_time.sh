#!/usr/bin/env bash
# The common-R search's cost (issue 23, certify/common_lyapunov.hpp): whole `stabilis design`
# processes on specs whose R of S = I is not proven over the parameter box, so that a
# semidefinite program (DSDP) proposes one and the branch and bound proves it, against the same
# spec with the ranges taken out, run side by side (ratios carry over between machines; seconds
# do not). Each row also gives the split that `design` prints on its `robust timing:` line.
#   spring      ẍ + ẋ + (k + 4)x + x³/10 = u, k in [4, 8] (the test spec of
#               tests/pipeline/robust_design_test.cpp), psi = 0.25;
#   fuel cell   problems/fuel_cell_robust.yaml with ±60 % instead of ±10 % (the R of S = I holds
#               to about ±40 %).
# Usage: tools/bench/common_lyapunov_time.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
build="${1:-build}"
repeats="${2:-3}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # best
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cat >"$work/spring.yaml" <<'EOF'
stabilis: 1
name: spring
parameters:
  k: {value: 6, range: [4, 8]}
states: [x1, x2]
inputs: [u1]
dynamics:
  x1: x2
  x2: -k*x1 - x2 - x1^3/10 + u1
operating_point:
  states: [0, 0]
  inputs: [0]
controller:
  gains: [[4, 0]]
certificate:
  psi: 0.25
EOF
sed 's/k: {value: 6, range: \[4, 8\]}/k: 6/' "$work/spring.yaml" >"$work/spring_nominal.yaml"
sed 's/tolerance: 10%/tolerance: 60%/g' "$here/problems/fuel_cell_robust.yaml" >"$work/fuel_cell.yaml"
sed -E 's/, tolerance: 10%//g' "$here/problems/fuel_cell_robust.yaml" >"$work/fuel_cell_nominal.yaml"

printf "%-10s %-14s %10s %10s %8s  %s\n" plant status "ranges(s)" "nominal(s)" ratio "split (from the design's output)"
for plant in spring fuel_cell; do
  "$bin" design "$work/$plant.yaml" -o "$work/out" >"$work/text" 2>&1 || true
  status=$(grep -oE '^certificate: [a-z_]+' "$work/text" | head -1 | cut -d' ' -f2)
  split=$(grep -E '^  robust timing:' "$work/text" | sed 's/^  robust timing: //')
  t_ranges=$(best "$bin" design "$work/$plant.yaml" -o "$work/out")
  t_nominal=$(best "$bin" design "$work/${plant}_nominal.yaml" -o "$work/out")
  ratio=$(echo "$t_ranges $t_nominal" | awk '{printf "%.2f", $1 / $2}')
  printf "%-10s %-14s %10.3f %10.3f %8s  %s\n" "$plant" "$status" "$t_ranges" "$t_nominal" "$ratio" "$split"
done
