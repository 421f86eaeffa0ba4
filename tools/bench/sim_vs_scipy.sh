#!/bin/sh
# Noise-free manipulator closed loop, 10 s from x0 = 5·1, rtol 1e-8, atol 1e-10, analytic
# Jacobian: Stabilis (CVODE BDF) against scipy's solve_ivp in the same run, with the final-state
# error of each against a tight Radau reference. Target: ours ≤ 1.0 × LSODA at equal accuracy.
# Also prints bench_sim's noisy and Monte Carlo figures. Needs Debian's python3-scipy (installs
# it when missing; the tests never need it).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
python=/usr/bin/python3
$python -c "import scipy" 2>/dev/null || apt-get install -y python3-scipy > /dev/null
model=$(mktemp /tmp/stabilis-manipulator-XXXXXX.py)
out=$("$root/build/bin/bench_sim" --python-model "$model" --repeats 5)
echo "$out"
ms=$(echo "$out" | awk '/^noise-free/ {print $2}')
final=$(echo "$out" | awk '/^final_state/ {print $2, $3, $4, $5, $6, $7}')
$python "$root/tools/bench/sim_vs_scipy.py" "$model" "$ms" $final
rm -f "$model"
