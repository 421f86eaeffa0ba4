#!/usr/bin/env bash
# Times whole `stabilis verify` processes (issue #15 target: <= 0.5 s per bundled design, the
# nonlinear part included) on every checked-in design (reports/*/design.json) and on the certified
# test designs it makes (the pendulum with irrational A and B), next to `stabilis check` of the
# same spec run in turn: the ratio verify/check is what to compare across machines (the same build
# runs twice as slow on some of them), the absolute time what the target is about.
# Usage: tools/bench/verify_time.sh [BUILD_DIR] [REPEATS]   (best of REPEATS, default 5)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"
repeats="${2:-5}"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # best
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$bin" design "$here/tests/cli/specs/pendulum_trim.yaml" --psi 1 -o "$scratch/pendulum_trim" >/dev/null
cases=()
for d in "$here"/reports/*/design.json; do
  name=$(basename "$(dirname "$d")")
  cases+=("$name|$d|$here/problems/$name.yaml")
done
cases+=("pendulum_trim (test)|$scratch/pendulum_trim/design.json|$here/tests/cli/specs/pendulum_trim.yaml")
printf "%-26s %-14s %10s %10s %8s %8s\n" design verdict "verify (s)" "check (s)" ratio target
for c in "${cases[@]}"; do
  IFS='|' read -r name design spec <<<"$c"
  verdict=$( ("$bin" verify "$design" --spec "$spec" 2>/dev/null || true) | tail -1 | cut -d: -f1 | sed "s/ (exact)//; s/ (rigorous)//")
  v=$(best "$bin" verify "$design" --spec "$spec")
  k=$(best "$bin" check "$spec")
  printf "%-26s %-14s %10.3f %10.3f %8.2f %8s\n" "$name" "$verdict" "$v" "$k" \
    "$(awk -v a="$v" -v b="$k" 'BEGIN { print a / b }')" "$(awk -v t="$v" 'BEGIN { print (t <= 0.5) ? "ok" : "MISSED" }')"
done
