#!/bin/sh
# Noise-free manipulator closed loop, 10 s from x0 = 5·1, rtol 1e-8, atol 1e-10, analytic
# Jacobian: Stabilis (CVODE BDF, Rodas4, ExpRK4) against scipy's solve_ivp in the same run, with the
# final-state error of each against a tight Radau reference. Target: ours ≤ 1.0 × LSODA at equal
# accuracy. Also prints bench_sim's noisy (target ≤ 20 ms) and Monte Carlo (≤ 2 s on 2 cores)
# figures for the three integrators, each with its ratio to the target. Needs Debian's python3-scipy
# (installs it when missing; the tests never need it).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
python=/usr/bin/python3
$python -c "import scipy" 2>/dev/null || apt-get install -y python3-scipy > /dev/null
model=$(mktemp /tmp/stabilis-manipulator-XXXXXX.py)
out=$("$root/build/bin/bench_sim" --python-model "$model" --repeats 5)
echo "$out"
echo
echo "against the targets (ratio <= 1 meets it):"
echo "$out" | sed -n 's/^\(.*rtol [^ ]*\).*(target \(.*\): ratio \([0-9.]*\)).*/  \1   target \2   ratio \3/p' | tr -s ' '
echo
args=""
for integrator in cvode rosenbrock exponential; do
  suffix=$([ $integrator = cvode ] && echo "" || echo "-$integrator")
  ms=$(echo "$out" | awk -v key="noise-free$suffix" '$1 == key {print $2}')
  final=$(echo "$out" | awk -v key="final_state$suffix" '$1 == key {print $2, $3, $4, $5, $6, $7}')
  args="$args $integrator $ms $final"
done
$python "$root/tools/bench/sim_vs_scipy.py" "$model" $args
rm -f "$model"
