#!/usr/bin/env bash
# The region certificate's cost against the state dimension (issue 21: "cost against the state
# dimension, n = 2...8: give the growth"). A chain of N = 1..4 carts on hardening springs (wall -
# k - m1 - k - m2 ..., F = k d + kn d^3, each cart damped to the ground and pushed by its own
# force; n = 2N states, N inputs, full state feedback placing -1, -1.5, ..., the shape S = I at
# psi = 0.5) is designed by the whole `stabilis design` process, each N alternating run by run with
# the N = 1 spec, so that the ratio t(N)/t(1) carries over between machines. The region proof has no
# subdivision of the state box (one enclosure of the Hessians over the box around Omega_c; see
# lib/stabilis/certify/region.hpp), so the cost grows with the n^3 second derivatives to compile
# and enclose and with the falsification scan; the table also gives the certified level c, the
# falsification level c_f and their ratio (the tightness of issue 21), and the direct decrease
# proof's level (certificate.decrease), its ratio to c_f and the sub-boxes its proof took, and, when
# the shell proof took it past the Jacobian condition, that condition's level and the shell's
# sub-boxes (decrease_shell.hpp).
# Usage: tools/bench/region_dimension.sh [BUILD_DIR] [REPEATS]   (median of REPEATS, default 5)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"
repeats="${2:-5}"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # wall, median
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

chain_spec() {  # chain_spec N FILE
  python3 - "$1" "$2" <<'PY'
import sys
N, path = int(sys.argv[1]), sys.argv[2]
lines = ["stabilis: 1", f"name: chain_{N}", f"title: {N} carts on hardening springs", "parameters:"]
for i in range(1, N + 1):
    lines += [f"  m{i}: {{value: {1.0 - 0.1 * (i - 1):.2f}, unit: kg}}", f"  k{i}: {{value: {4.0 - 0.5 * (i - 1):.2f}, unit: N/m}}",
              f"  c{i}: {{value: 0.3, unit: N s/m}}", f"  kn{i}: {{value: 0.5, unit: N/m3}}"]
lines.append("states:")
lines += [f"  - {{name: q{i}, unit: m}}" for i in range(1, N + 1)]
lines += [f"  - {{name: v{i}, unit: m/s}}" for i in range(1, N + 1)]
lines.append("inputs:")
lines += [f"  - {{name: F{i}, unit: N}}" for i in range(1, N + 1)]
lines.append("dynamics:")
lines += [f"  q{i}: v{i}" for i in range(1, N + 1)]
def spring(i):  # the force of spring i on cart i (spring i joins cart i-1, or the wall, to cart i)
    d = f"q{i}" if i == 1 else f"(q{i} - q{i - 1})"
    return f"k{i}*{d} + kn{i}*{d}^3"
for i in range(1, N + 1):
    force = f"F{i} - ({spring(i)}) - c{i}*v{i}"
    if i < N:
        force += f" + ({spring(i + 1)})"
    lines.append(f"  v{i}: ({force}) / m{i}")
lines += ["operating_point:", "  trim:", "    states: [" + ", ".join(["0"] * (2 * N)) + "]",
          "controller:", "  structure: full",
          "  eigenvalues: [" + ", ".join(f"{-1 - 0.5 * k:g}" for k in range(2 * N)) + "]",
          "certificate:", "  psi: 0.5"]
open(path, "w").write("\n".join(lines) + "\n")
PY
}

printf "%3s %3s %12s %10s %-10s %12s %12s %10s %12s %10s %8s %12s %8s\n" N n "median (s)" "t/t(N=1)" status c c_f "c/c_f" \
  "c_decrease" "c_d/c_f" "boxes" "inner_c" "shell"
for N in 1 2 3 4; do
  chain_spec "$N" "$scratch/chain_$N.yaml"
done
for N in 1 2 3 4; do
  times=() base=()
  for _ in $(seq "$repeats"); do
    times+=("$(wall "$bin" design "$scratch/chain_$N.yaml" -o "$scratch/out_$N")")
    base+=("$(wall "$bin" design "$scratch/chain_1.yaml" -o "$scratch/out_base")")
  done
  t=$(median "${times[@]}")
  t1=$(median "${base[@]}")
  "$bin" design "$scratch/chain_$N.yaml" -o "$scratch/out_$N" >/dev/null 2>&1 || true
  read -r status c cf cd boxes inner shell < <(python3 -c "
import json; c = json.load(open('$scratch/out_$N/design.json'))['certificate']
r = c.get('region', {}); d = c.get('decrease', {})
print(c['status'], r.get('c', 0), r.get('falsification_c', 0), d.get('c', 0), d.get('boxes', 0), d.get('inner_c', 0),
      d.get('shell_boxes', 0))")
  printf "%3d %3d %12.3f %10.2f %-10s %12.4g %12.4g %10.3g %12.4g %10.3g %8d %12.4g %8d\n" "$N" "$((2 * N))" "$t" \
    "$(echo "$t $t1" | awk '{print $1 / $2}')" "$status" "$c" "$cf" \
    "$(echo "$c $cf" | awk '{print ($2 > 0) ? $1 / $2 : 0}')" "$cd" \
    "$(echo "$cd $cf" | awk '{print ($2 > 0) ? $1 / $2 : 0}')" "$boxes" "$inner" "$shell"
done
