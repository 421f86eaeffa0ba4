#!/usr/bin/env bash
# Times whole `stabilis design` processes on the paper plants (issue 3 target: <= 0.2 s without
# the certificate stage) and with the certificate (region proof + NLopt estimate).
# Usage: tools/bench/design_time.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
build="${1:-build}"
repeats="${2:-5}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # best
printf "%-14s %18s %18s %8s\n" plant "design (s)" "with certificate" target
for p in fuel_cell manipulator; do
  plain=$(best "$bin" design "$here/problems/$p.yaml" --no-certificate)
  full=$(best "$bin" design "$here/problems/$p.yaml")
  printf "%-14s %18.3f %18.3f %8s\n" "$p" "$plain" "$full" \
    "$(awk -v t="$plain" 'BEGIN { print (t <= 0.2) ? "ok" : "MISSED" }')"
done
