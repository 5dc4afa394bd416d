#!/usr/bin/env bash
# Compares two builds of `examples/fsi_steps` on this shared, noisy VM: REPS pairs of
# runs, the order within a pair alternated so that a drift of the machine's speed
# favours neither, and the ratio B/A of each pair's µs a step summarised (geometric
# mean, median, how many pairs B won). An A/A run (one binary twice) shows the noise:
# on the 2-core VM, 40 pairs of `sheet 1000 2` gave 0.998, 17 of 40.
#
# usage: benchmarks/tools/paired.sh CASE STEPS THREADS REPS BINARY_A BINARY_B
#   e.g. benchmarks/tools/paired.sh sheet 1000 2 40 /tmp/fsi_before /tmp/fsi_after
# where each binary is a copy of target/release/examples/fsi_steps of one build.
set -euo pipefail
if [ $# -ne 6 ]; then
    sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
case_name=$1 steps=$2 threads=$3 reps=$4 a=$5 b=$6
run() { "$1" "$case_name" "$steps" "$threads" | grep -oE '[0-9.]+ µs per step' | cut -d' ' -f1; }
for i in $(seq "$reps"); do
    if (( i % 2 )); then ta=$(run "$a"); tb=$(run "$b"); else tb=$(run "$b"); ta=$(run "$a"); fi
    echo "$ta $tb"
done | python3 -c '
import math, statistics, sys
pairs = [tuple(map(float, line.split())) for line in sys.stdin]
ratios = [b / a for a, b in pairs]
mean = math.exp(sum(map(math.log, ratios)) / len(ratios))
print("A median %.1f, fastest %.1f µs a step" % (statistics.median(a for a, _ in pairs), min(a for a, _ in pairs)))
print("B median %.1f, fastest %.1f µs a step" % (statistics.median(b for _, b in pairs), min(b for _, b in pairs)))
print("B/A: geometric mean %.3f, median %.3f; B faster in %d of %d pairs"
      % (mean, statistics.median(ratios), sum(r < 1 for r in ratios), len(ratios)))
'
