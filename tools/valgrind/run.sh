#!/usr/bin/env bash
# Memcheck over the CLI (issue #8): `valgrind --error-exitcode=1 --leak-check=full` on
# `stabilis check`, `design`, `verify` and `export` (all three formats) for every problem in
# problems/, and one short `simulate --seeds 1` of the fuel cell (simulate/report with Monte Carlo
# are too slow under valgrind).
#
# Usage: tools/valgrind/run.sh [BUILD_DIR]   (default: build; any build WITHOUT sanitizers —
#        valgrind and ASan cannot run together; RelWithDebInfo gives readable stacks)
# Logs:  BUILD_DIR/valgrind/<problem>.<command>.log; one line per run on stdout.
# Exit:  0 when every run is clean, 1 when memcheck reported an error or a leak in any run.
#
# stabilis itself exits 1 for a negative verdict (e.g. "no region certified"), which is also
# valgrind's --error-exitcode here; so a run is judged by memcheck's own summary in its log
# ("ERROR SUMMARY: 0 errors"), and the command's exit status is printed beside it.
# Suppressions: tools/valgrind/stabilis.supp (third-party, one-time allocations only).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
bin="$build/bin/stabilis"
[ -x "$bin" ] || { echo "valgrind/run.sh: no $bin (build first)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind/run.sh: valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
if nm -D "$bin" 2>/dev/null | grep -q __asan_init || ldd "$bin" | grep -q libasan; then
  echo "valgrind/run.sh: $bin is built with sanitizers; use a plain build" >&2
  exit 2
fi

logs="$build/valgrind"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$logs"
# OpenBLAS would start one thread per core; one keeps the runs deterministic and lighter.
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
failures=0 runs=0

memcheck() {  # memcheck NAME ARGS...: one valgrind run of stabilis ARGS
  local name="$1"
  shift
  local log="$logs/$name.log" t0 t1 status
  t0=$(date +%s)
  valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,possible \
    --suppressions="$here/tools/valgrind/stabilis.supp" --num-callers=30 --log-file="$log" \
    "$bin" "$@" >"$work/out" 2>"$work/err"
  status=$?
  t1=$(date +%s)
  runs=$((runs + 1))
  local summary suppressed
  summary=$(grep -o "ERROR SUMMARY: [0-9]* errors" "$log" | tail -1)
  suppressed=$(grep -o "suppressed: [0-9]* from [0-9]*" "$log" | tail -1)
  if [ "$summary" = "ERROR SUMMARY: 0 errors" ]; then
    printf "clean  %-44s exit %d  %4ds  (%s)\n" "$name" "$status" $((t1 - t0)) "${suppressed:-suppressed: 0}"
  else
    printf "ERRORS %-44s exit %d  %4ds  %s  (%s)\n" "$name" "$status" $((t1 - t0)) "${summary:-no summary}" "$log"
    failures=$((failures + 1))
  fi
  return 0
}

for spec in "$here"/problems/*.yaml; do
  p="$(basename "$spec" .yaml)"
  memcheck "$p.check" check "$spec"
  memcheck "$p.design" design "$spec" -o "$work/$p"
  design="$work/$p/design.json"
  if [ ! -f "$design" ]; then  # no controller section (seed-2 problems): nothing to verify/export
    printf "skip   %-44s (design wrote no design.json: %s)\n" "$p.verify/export" "$(head -c 120 "$work/err" | tr '\n' ' ')"
    continue
  fi
  memcheck "$p.verify" verify "$design" --spec "$spec"
  memcheck "$p.export-c" export "$design" --format c-header -o "$work/$p/gains.h"
  memcheck "$p.export-cpp" export "$design" --format cpp-header -o "$work/$p/gains.hpp"
  memcheck "$p.export-json" export "$design" --format json -o "$work/$p/gains.json"
done
memcheck "fuel_cell.simulate" simulate "$here/problems/fuel_cell.yaml" --seeds 1 -o "$work/sim"

echo "valgrind: $runs runs, $failures with memcheck errors (logs in $logs)"
[ "$failures" -eq 0 ]
