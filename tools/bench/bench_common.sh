# Shared by the timed benchmark scripts (tools/bench/*_time.sh); sourced, not run.
# best CMD...: the best wall time of $repeats runs of CMD (output discarded, failures ignored), in s.
best() {
  local best=999
  for _ in $(seq "$repeats"); do
    local t0 t1
    t0=$(date +%s.%N); "$@" >/dev/null 2>&1 || true; t1=$(date +%s.%N)
    best=$(echo "$best $t0 $t1" | awk '{d = $3 - $2; print (d < $1) ? d : $1}')
  done
  echo "$best"
}
# wall CMD...: the wall time of one run of CMD (output discarded, failures ignored), in s.
wall() {
  local t0 t1
  t0=$(date +%s.%N); "$@" >/dev/null 2>&1 || true; t1=$(date +%s.%N)
  echo "$t0 $t1" | awk '{print $2 - $1}'
}
# median X...: the median of the numbers (the mean of the middle two for an even count).
median() {
  printf "%s\n" "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
