#!/usr/bin/env bash
# Builds the fuzz targets (if needed) and runs each for SECONDS, one after the other.
#
#   tools/fuzz/run.sh SECONDS [TARGET...]      (default: every target)
#
# Targets: spec expression matrix_market design_json npy. Builds in build-fuzz/ at the repository
# root (clang++, nice 19, -j1). Each target starts from build-fuzz/corpus/<target>/ (the grown
# corpus, kept between runs) and the seeds in tools/fuzz/corpus/<target>/ (never written).
# Crash/timeout/OOM inputs go to build-fuzz/artifacts/<target>/, logs to build-fuzz/logs/.
# Prints, per target, executions, exec/s, the final cov:/ft: and whether it crashed; exits 1
# if any target crashed (a crash, an escaped non-InputError exception, a sanitizer report, a
# timeout or an out-of-memory), 2 on a usage or build error.
set -uo pipefail

usage() { echo "usage: $0 SECONDS [spec|expression|matrix_market|design_json|npy ...]" >&2; exit 2; }
[[ $# -ge 1 && $1 =~ ^[0-9]+$ && $1 -gt 0 ]] || usage
seconds=$1
shift

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$root/build-fuzz
all_targets=(spec expression matrix_market design_json npy)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")

# Longest input per target: big enough for the seeds (specs ~2.5 KB, design.json ~5.5 KB),
# small enough to keep executions fast.
declare -A max_len=([spec]=8192 [expression]=1024 [matrix_market]=4096 [design_json]=16384 [npy]=512)
for t in "${targets[@]}"; do
  [[ -n ${max_len[$t]:-} ]] || { echo "unknown target '$t'" >&2; usage; }
done

if [[ ! -f $build/CMakeCache.txt ]]; then
  nice -n 19 cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
    || exit 2
fi
nice -n 19 cmake --build "$build" -j1 || exit 2

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/lsan.supp}

failed=0
summary=()
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  log=$build/logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  echo "== fuzz_$t: ${seconds}s (log: $log)"
  start=$(date +%s)
  marker=$build/logs/.$t.start
  touch "$marker"
  nice -n 19 "$build/fuzz_$t" "$corpus" "$here/corpus/$t" \
    -dict="$here/dict/$t.dict" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len="${max_len[$t]}" \
    -artifact_prefix="$artifacts/" -print_final_stats=1 >"$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  [[ -n $execs ]] || execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$last")
  if [[ $rc -eq 0 ]] && ! grep -qE '^(==[0-9]+== ?ERROR|SUMMARY: [A-Za-z]+Sanitizer|SUMMARY: libFuzzer|fuzz: (an|a non|InputError names))' "$log"; then
    verdict="no crash"
  else
    failed=1
    kind=$(grep -m1 -E '^(==[0-9]+== ?ERROR|fuzz: (an|a non|InputError names)|.*runtime error:)' "$log" | cut -c1-160)
    found=$(find "$artifacts" -type f -newer "$marker" -printf '%f ')
    verdict="CRASHED (exit $rc): ${kind:-see log}; inputs in $artifacts: ${found:-none}"
  fi
  line=$(printf '%-14s %4ss  execs %-10s exec/s %-7s cov %-6s ft %-6s %s' "$t" "$elapsed" \
         "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$verdict")
  echo "$line"
  summary+=("$line")
done

echo
echo "== summary"
printf '%s\n' "${summary[@]}"
exit $failed
