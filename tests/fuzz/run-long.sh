#!/bin/sh
# The long run of the parser fuzzers: each to at least a million executions (docs/safety.md,
# "Fuzzing", has the figures). Build first:
#
#   cmake --preset fuzz && cmake --build --preset fuzz
#   tests/fuzz/run-long.sh                      # every parser harness, 1 200 000 runs each
#   RUNS=5000000 tests/fuzz/run-long.sh program # one harness, longer
#
# Each harness starts from its committed seed corpus (corpus/<name>/) plus what earlier long
# runs found (build/fuzz/tests/fuzz/long/<name>/), writes its log to
# build/fuzz/tests/fuzz/long/<name>.log and any crashing input to .../long/crash-<name>-*.
# The committed corpus is not touched; to keep what a run found, minimise it into the seeds:
#
#   build/fuzz/tests/fuzz/fuzz_<name> -merge=1 tests/fuzz/corpus/<name> build/fuzz/tests/fuzz/long/<name>
#
# Exit status: non-zero if any harness found a crash, a leak, a timeout or ran out of memory.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${BUILD_DIR:-$root/build/fuzz}/tests/fuzz
runs=${RUNS:-1200000}
names=${*:-description obstacles program can_section}
out=$bin/long
mkdir -p "$out"
status=0
for name in $names; do
  exe=$bin/fuzz_$name
  [ -x "$exe" ] || { echo "run-long.sh: $exe is not built (cmake --build --preset fuzz)" >&2; exit 2; }
  mkdir -p "$out/$name"
  echo "fuzz_$name: $runs runs ..."
  start=$(date +%s)
  if ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1} \
     UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
     "$exe" -runs="$runs" -timeout=5 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
       -dict="$here/json.dict" -artifact_prefix="$out/crash-$name-" \
       "$out/$name" "$here/corpus/$name" >"$out/$name.log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
  fi
  secs=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$name.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$out/$name.log" | tail -1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$out/$name.log" | tail -1)
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$out/$name.log" | tail -1)
  echo "fuzz_$name: $result, $execs executions in $secs s ($rate exec/s), $cov, $corp"
done
exit $status
