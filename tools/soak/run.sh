#!/usr/bin/env bash
# Verifier soaks (issues #8 and #15): random honest and tampered claims through the independent
# verifiers. Two programs (each file's header says what is generated and how falseness is
# established independently of the verifier):
#   linear     tools/soak/soak_verify.cpp: random closed loops A_C and their Lyapunov
#              certificates through certify::verify::VerifyCertificate;
#   nonlinear  tools/soak/soak_nonlinear.cpp: random nonlinear plants as spec YAML through the
#              design stage (pipeline::ComputeDesign) and the whole-design verifier
#              certify::verify::VerifyDesign, honest documents and single-field tamperings;
#              with its robust twin: a share of the plants with parameter ranges (robust
#              certificates), witnesses at the box's vertices, and robust tamperings.
#
# Usage: tools/soak/run.sh [linear|nonlinear|all] N [SEED]
#   MODE   linear (the default, so `run.sh N [SEED]` is the linear soak as before), nonlinear, or
#          all: the nonlinear soak with N checks, then the linear one with LINEAR_N checks
#   N      checks in total, split over the jobs (a check is one verifier call)
#   SEED   first seed (default 1); with JOBS > 1, job k uses SEED + k
# Environment:
#   SOAK_BUILD_DIR    build folder (default build-soak): configured here, Release, with
#                     -DSTABILIS_BUILD_SOAK=ON and without tests/benchmarks, if a program is missing
#   JOBS              parallel processes (default 1), each N/JOBS checks
#   NICE              their niceness (default 19: a soak in the background of other work)
#   MAX_N             largest n of the linear soak (default 50)
#   NL_MAX_N          largest n of the nonlinear soak (default 8, at most 8)
#   TAMPERS_PER_KIND  nonlinear: tamperings of each kind per certified design (default 2)
#   ROBUST_SHARE      nonlinear: share of plants given parameter ranges (default 0.35; 0: none)
#   LINEAR_N          linear checks in mode all (default N)
# Output: progress every 10^4 checks and a final summary per job, in SOAK_BUILD_DIR/soak/:
#   linear     job-K.log, false_verified-K.txt
#   nonlinear  nonlinear-job-K.log, nonlinear-false_verified-K.txt, and nonlinear-kept/ (the spec
#              and design.json of every unexpected honest outcome, with the command that
#              reproduces it: soak_nonlinear 1 --seed S --round R)
# Exit 1 when a job found a false VERIFIED (a verifier bug: that job stops at once and writes the
# case to its false_verified file) or failed, 0 otherwise.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mode=linear
case "${1:-}" in
  linear | nonlinear | all) mode="$1"; shift ;;
esac
count="${1:?usage: tools/soak/run.sh [linear|nonlinear|all] N [SEED]}"
seed="${2:-1}"
build="${SOAK_BUILD_DIR:-$here/build-soak}"
jobs="${JOBS:-1}"
max_n="${MAX_N:-50}"
nl_max_n="${NL_MAX_N:-8}"
per_kind="${TAMPERS_PER_KIND:-2}"
robust_share="${ROBUST_SHARE:-0.35}"
linear_count="${LINEAR_N:-$count}"
niceness="${NICE:-19}"

if [ ! -x "$build/bin/soak_verify" ] || [ ! -x "$build/bin/soak_nonlinear" ]; then
  nice -n 19 cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSTABILIS_BUILD_SOAK=ON \
    -DSTABILIS_BUILD_TESTS=OFF -DSTABILIS_BUILD_BENCHMARKS=OFF >/dev/null
  nice -n 19 cmake --build "$build" --target soak_verify soak_nonlinear -j1
fi
mkdir -p "$build/soak" "$build/soak/nonlinear-kept"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

# run_jobs NAME TOTAL PROGRAM [FLAGS...]: JOBS processes of PROGRAM with TOTAL/JOBS checks each;
# the log and dump names of job k start with NAME (empty: the linear soak's names, as before).
run_jobs() {
  local name="$1" total="$2" program="$3"
  shift 3
  local per_job=$(((total + jobs - 1) / jobs)) pids=() status=0 k
  for k in $(seq 0 $((jobs - 1))); do
    nice -n "$niceness" "$program" "$per_job" "$@" --seed $((seed + k)) --report-every 10000 \
      --dump "$build/soak/${name}false_verified-$k.txt" >"$build/soak/${name}job-$k.log" 2>&1 &
    pids+=($!)
  done
  for k in "${!pids[@]}"; do
    if ! wait "${pids[$k]}"; then
      status=1
      echo "soak: ${name:-linear-}job $k reported a FALSE VERIFIED or failed; see $build/soak/${name}job-$k.log" >&2
    fi
  done
  for k in $(seq 0 $((jobs - 1))); do
    echo "== ${name:-linear-}job $k (seed $((seed + k)))"
    sed -n '/^final:/,$p' "$build/soak/${name}job-$k.log"
  done
  return "$status"
}

linear=("$build/bin/soak_verify" --max-n "$max_n")
nonlinear=("$build/bin/soak_nonlinear" --max-n "$nl_max_n" --tampers-per-kind "$per_kind"
  --robust-share "$robust_share"
  --keep "$build/soak/nonlinear-kept")
status=0
case "$mode" in
  linear) run_jobs "" "$count" "${linear[@]}" || status=1 ;;
  nonlinear) run_jobs nonlinear- "$count" "${nonlinear[@]}" || status=1 ;;
  all)
    run_jobs nonlinear- "$count" "${nonlinear[@]}" || status=1
    run_jobs "" "$linear_count" "${linear[@]}" || status=1
    ;;
esac
exit "$status"
