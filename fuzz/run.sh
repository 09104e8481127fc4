#!/bin/sh
# The long fuzz run (see README.md): each target in turn on one core, for
# SECONDS each (default 1200), resuming its corpus if it has one.
#   ./run.sh [SECONDS] [TARGET...]
set -e
cd "$(dirname "$0")"
secs="${1:-1200}"
[ $# -gt 0 ] && shift
targets="${*:-config flatten mcap}"
bin="${CARGO_TARGET_DIR:-/work/tgt-gate-fuzz}/debug"
out="${FUZZ_OUT:-${CARGO_TARGET_DIR:-/work/tgt-gate-fuzz}/runs}"
export AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_AFFINITY=1 AFL_NO_UI=1
for t in $targets; do
    input="seeds/$t"
    # Resume a previous run of this target.
    [ -d "$out/$t/default/queue" ] && input=-
    nice -n 19 afl-fuzz -V "$secs" -i "$input" -o "$out/$t" -t 2000 -m none \
        -x dict/"$t".dict -- "$bin/$t" > "$out/$t.log" 2>&1 || true
    grep -E "execs_done|bitmap_cvg|edges_found|saved_crashes|saved_hangs" "$out/$t/default/fuzzer_stats" |
        sed "s/^/$t: /"
done
