#!/usr/bin/env bash
# The cart-pole's certification time (issue 21 target: <= 2 s for the whole `stabilis design`
# process of problems/cart_pole.yaml, certificate and falsification scan included), timed side by
# side with `stabilis design problems/fuel_cell.yaml`: the two alternate, run by run, so that a
# busy machine slows both alike, and the ratio cart_pole/fuel_cell is what to compare across
# machines; the seconds are what the target is about. Also prints the cart-pole's certificate:
# its status, level c and ball radius, the falsification level c_f and the ratios c/c_f and
# sqrt(c/c_f) (issue 21's tightness targets: >= 0.25 and >= 0.5), and the shape search's gain in
# ball radius over S = I (the spec asks for `S: optimize`); for the direct decrease proof also the
# Jacobian condition's own level and the shell's sub-boxes beyond it.
# Usage: tools/bench/cart_pole_time.sh [BUILD_DIR] [REPEATS]   (median of REPEATS, default 7)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"
repeats="${2:-7}"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "no $bin: build first" >&2; exit 2; }
source "$here/tools/bench/bench_common.sh"  # wall, median
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

cart=() fuel=()
for _ in $(seq "$repeats"); do
  cart+=("$(wall "$bin" design "$here/problems/cart_pole.yaml" -o "$scratch/cart_pole")")
  fuel+=("$(wall "$bin" design "$here/problems/fuel_cell.yaml" -o "$scratch/fuel_cell")")
done
t_cart=$(median "${cart[@]}")
t_fuel=$(median "${fuel[@]}")

printf "%-12s %12s %12s\n" spec "median (s)" "of runs"
printf "%-12s %12.3f %12d\n" cart_pole "$t_cart" "$repeats"
printf "%-12s %12.3f %12d\n" fuel_cell "$t_fuel" "$repeats"
printf "ratio cart_pole/fuel_cell: %.2f\n" "$(echo "$t_cart $t_fuel" | awk '{print $1 / $2}')"
printf "target: cart_pole design <= 2 s: %s\n" "$(awk -v t="$t_cart" 'BEGIN { print (t <= 2) ? "met" : "MISSED" }')"
python3 - "$scratch/cart_pole/design.json" <<'PY'
import json, math, sys
c = json.load(open(sys.argv[1]))["certificate"]
r = c.get("region", {})
level, cf = r.get("c", 0.0), r.get("falsification_c", 0.0)
print("cart_pole certificate: %s (%s), c = %.4g, ball radius = %.4g" % (c["status"], c["bound"], level, r.get("radius", 0.0)))
if level > 0 and cf > 0:
    ratio = level / cf
    print("falsification level c_f = %.4g: c/c_f = %.3g (target >= 0.25: %s), radius ratio = %.3g (target >= 0.5: %s)"
          % (cf, ratio, "met" if ratio >= 0.25 else "MISSED", math.sqrt(ratio), "met" if math.sqrt(ratio) >= 0.5 else "MISSED"))
else:
    print("no falsification level (no region, or the scan found no level with V' >= 0)")
d = c.get("decrease")
if d and d.get("c", 0) > 0 and cf > 0:
    ratio = d["c"] / cf
    print("direct decrease proof: c = %.4g (%.3gx the level above), phi' = %.4g: c/c_f = %.3g (target >= 0.25: %s), "
          "radius ratio = %.3g (target >= 0.5: %s)" % (d["c"], d["c"] / level if level > 0 else 0, d["phi"], ratio,
          "met" if ratio >= 0.25 else "MISSED", math.sqrt(ratio), "met" if math.sqrt(ratio) >= 0.5 else "MISSED"))
    if d.get("inner_c", 0) > 0:
        print("  of it: the Jacobian condition to c = %.4g (c/c_f = %.3g), the shell beyond it in %d sub-boxes"
              % (d["inner_c"], d["inner_c"] / cf, d.get("shell_boxes", 0)))
s = c.get("shape_search")
if s:
    base = s["candidates"][0]
    print("shape search (S: optimize): %d shapes, chosen %d, ball %.4g against S = I's %.4g (gain %.3gx)"
          % (len(s["candidates"]), s["chosen"], r.get("radius", 0.0), base["region_radius"], s["radius_gain"]))
PY
