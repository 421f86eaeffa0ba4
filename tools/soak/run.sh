#!/usr/bin/env bash
# Verifier soak (issue #8): N random honest and perturbed certificates through the independent
# verifier (tools/soak/soak_verify.cpp says what is generated and how falseness is established).
#
# Usage: tools/soak/run.sh N [SEED]
#   N      checks in total (each honest claim is followed by one perturbed one)
#   SEED   first seed (default 1); with JOBS > 1, job k uses SEED + k
# Environment:
#   SOAK_BUILD_DIR  build folder (default build-soak): configured here, Release, with
#                   -DSTABILIS_BUILD_SOAK=ON and without tests/benchmarks, if it has no soak_verify
#   JOBS            parallel processes (default 1), each N/JOBS checks
#   NICE            their niceness (default 19: a soak in the background of other work)
#   MAX_N           largest n (default 50)
# Output: progress every 10^4 checks and a final summary per job (SOAK_BUILD_DIR/soak/job-K.log).
# Exit 1 when a job found a false VERIFIED (a verifier bug: that job stops at once and writes the
# case to SOAK_BUILD_DIR/soak/false_verified-K.txt), 0 otherwise.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
count="${1:?usage: tools/soak/run.sh N [SEED]}"
seed="${2:-1}"
build="${SOAK_BUILD_DIR:-$here/build-soak}"
jobs="${JOBS:-1}"
max_n="${MAX_N:-50}"
niceness="${NICE:-19}"

if [ ! -x "$build/bin/soak_verify" ]; then
  nice -n 19 cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSTABILIS_BUILD_SOAK=ON \
    -DSTABILIS_BUILD_TESTS=OFF -DSTABILIS_BUILD_BENCHMARKS=OFF >/dev/null
  nice -n 19 cmake --build "$build" --target soak_verify -j1
fi
mkdir -p "$build/soak"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

per_job=$(( (count + jobs - 1) / jobs ))
pids=()
for k in $(seq 0 $((jobs - 1))); do
  nice -n "$niceness" "$build/bin/soak_verify" "$per_job" --seed $((seed + k)) --max-n "$max_n" \
    --report-every 10000 --dump "$build/soak/false_verified-$k.txt" >"$build/soak/job-$k.log" 2>&1 &
  pids+=($!)
done
status=0
for k in "${!pids[@]}"; do
  if ! wait "${pids[$k]}"; then
    status=1
    echo "soak: job $k reported a FALSE VERIFIED or failed; see $build/soak/job-$k.log" >&2
  fi
done
for k in $(seq 0 $((jobs - 1))); do
  echo "== job $k (seed $((seed + k)))"
  sed -n '/^final:/,$p' "$build/soak/job-$k.log"
done
exit "$status"
