#!/usr/bin/env bash
# A/B comparison of two (or more) builds of vgt_controller_bench on a noisy machine: runs the
# binaries alternately, 3 rounds of 7 repetitions each, every run after a short warm-up, and
# prints the minimum and the median CPU time per benchmark and binary. Back-to-back runs of
# one binary scatter by up to 25 % on the development VM; alternating spreads the drift
# evenly over the candidates.
#
#   tests/bench/ab-compare.sh FILTER BINARY_A BINARY_B [...]
#   e.g. tests/bench/ab-compare.sh '^Step/sers-8dof$|Part/' /tmp/bench-before build/release/tests/bench/vgt_controller_bench
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n 2,9p "$0" >&2
  exit 2
fi
filter=$1
shift
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for round in 1 2 3; do
  for i in $(seq 1 $#); do
    bin=${!i}
    "$bin" --benchmark_filter="$filter" --benchmark_min_time=0.3 >/dev/null 2>&1
    "$bin" --benchmark_filter="$filter" --benchmark_repetitions=7 --benchmark_min_time=0.2 2>/dev/null |
      sed 's/\x1b\[[0-9;]*m//g' >>"$out/$i.txt"
  done
done
for i in $(seq 1 $#); do
  python3 - "${!i}" "$out/$i.txt" <<'PY'
import re, statistics, sys
times = {}
for line in open(sys.argv[2]):
    m = re.match(r'^(\S+)\s+([\d.]+) us\s+([\d.]+) us\s+\d+\s*$', line)
    if m and not re.search(r'_(mean|median|stddev|cv)$', m.group(1)):
        times.setdefault(m.group(1), []).append(float(m.group(3)))
print(sys.argv[1])
for name, v in times.items():
    print('  %-32s min %.3f us  median %.3f us  (n=%d)' % (name, min(v), statistics.median(v), len(v)))
PY
done
