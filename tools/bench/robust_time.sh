#!/usr/bin/env bash
# The robust certificate's cost (issue 23): whole `stabilis design` processes with k uncertain
# parameters against the same spec without ranges, run side by side (ratios, not seconds, are what
# carries over between machines), and the seconds for the issue's absolute target (the manipulator
# with 8 uncertain parameters: <= 10 s for the whole design process).
#   fuel cell   the bundled fuel_cell_robust.yaml's plant with its certified pick replaced by the
#               gains it picks (so that every k designs the same K), 2 % tolerances on the first k
#               of Tm, VA, VC, Rm, Ac, Nm, Fm, Pop;
#   manipulator manipulator_embedded.yaml with 20 % on the first k of J1, J2, J3, m1, m2, m3, l1, g;
#   mass_chain  tools/bench/specs/mass_chain.yaml (12 parameters) with 2 % on the first k = 1..12.
# Each row: k, the sub-boxes of the designer's bound, the certificate's status, the time with ranges,
# the nominal time and their ratio.
# Usage: tools/bench/robust_time.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
build="${1:-build}"
repeats="${2:-3}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # best
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# with_ranges SPEC OUT TOLERANCE NAME...: SPEC with `tolerance: TOLERANCE` on each NAME's long form.
with_ranges() {
  local spec="$1" out="$2" tol="$3"
  shift 3
  cp "$spec" "$out"
  for name in "$@"; do
    sed -i -E "s/^  ($name): +\{value: ([^,}]+)(.*)\}/  \1: {value: \2\3, tolerance: $tol}/" "$out"
  done
}

# The fuel cell with fixed gains: the certified pick's K and psi, read from its design.
"$bin" design "$here/problems/fuel_cell_robust.yaml" -o "$work/pick" >/dev/null 2>&1 || true
gains=$(python3 -c "
import json; d = json.load(open('$work/pick/design.json'))
K = d['controller']['K']; print(K[0][0], K[1][1], K[2][2], d['certificate']['psi'])")
read -r k1 k2 k3 psi <<<"$gains"
sed -E 's/(Tm|VA|VC):  \{value: ([^,]+), unit: ([^,]+), tolerance: 10%\}/\1:  {value: \2, unit: \3}/' \
  "$here/problems/fuel_cell_robust.yaml" >"$work/fc0.yaml"
python3 - "$work/fc0.yaml" "$k1" "$k2" "$k3" "$psi" <<'PY'
import re, sys
path, k1, k2, k3, psi = sys.argv[1:]
text = open(path).read()
text = re.sub(r"  pick:\n(    .*\n)+", "  gains: {u1: {x1: %s}, u2: {x2: %s}, u3: {x3: %s}}\n" % (k1, k2, k3), text)
text = text.replace("certificate:\n", "certificate:\n  psi: %s\n" % psi) if "certificate:" in text else text + "certificate:\n  psi: %s\n" % psi
open(path, "w").write(text)
PY
sed -i -E 's/^(  (Rm|Ac|Nm|Fm|Pop)): +([0-9.e]+)$/\1: {value: \3}/; s/^(  (Rm|Ac|Nm|Fm|Pop)): +\{value: ([^,}]+)(.*)\}/\1: {value: \3\4}/' "$work/fc0.yaml"

report() {  # report PLANT K SPEC NOMINAL_TIME
  local plant="$1" k="$2" spec="$3" nominal="$4"
  local t boxes status
  t=$(best "$bin" design "$spec" -o "$work/out")
  "$bin" design "$spec" -o "$work/out" >/dev/null 2>&1 || true
  read -r boxes status < <(python3 -c "
import json; c = json.load(open('$work/out/design.json'))['certificate']
print(c.get('robust', {}).get('sub_boxes', 0), c['status'])")
  printf "%-12s %3s %10s %-12s %10.3f %10.3f %8.2f\n" "$plant" "$k" "$boxes" "$status" "$t" "$nominal" \
    "$(echo "$t $nominal" | awk '{print $1 / $2}')"
}

printf "%-12s %3s %10s %-12s %10s %10s %8s\n" plant k sub-boxes status "ranges(s)" "nominal(s)" ratio
fc_nominal=$(best "$bin" design "$work/fc0.yaml" -o "$work/out")
names=(Tm VA VC Rm Ac Nm Fm Pop)
for k in 1 2 4 8; do
  with_ranges "$work/fc0.yaml" "$work/fc_$k.yaml" "2%" "${names[@]:0:$k}"
  report fuel_cell "$k" "$work/fc_$k.yaml" "$fc_nominal"
done
m_nominal=$(best "$bin" design "$here/problems/manipulator_embedded.yaml" -o "$work/out")
mnames=(J1 J2 J3 m1 m2 m3 l1 g)
for k in 1 2 4 8; do
  with_ranges "$here/problems/manipulator_embedded.yaml" "$work/m_$k.yaml" "20%" "${mnames[@]:0:$k}"
  report manipulator "$k" "$work/m_$k.yaml" "$m_nominal"
done
# 12 uncertain parameters: the three-cart chain (tools/bench/specs/mass_chain.yaml), 2 % on the
# first k of its masses, springs, dampers and hardening coefficients.
chain="$here/tools/bench/specs/mass_chain.yaml"
c_nominal=$(best "$bin" design "$chain" -o "$work/out")
cnames=(m1 m2 m3 k1 k2 k3 c1 c2 c3 kn1 kn2 kn3)
for k in 1 2 4 8 12; do
  with_ranges "$chain" "$work/c_$k.yaml" "2%" "${cnames[@]:0:$k}"
  report mass_chain "$k" "$work/c_$k.yaml" "$c_nominal"
done
echo "target: manipulator with 8 uncertain parameters <= 10 s for the whole design process"
