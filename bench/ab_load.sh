#!/bin/sh
# The load-robust measure of bench_isph ab= (doc/perf.md section 6): the same code against itself
# (ab=self: two twin solvers stepped AB BA ...), first on the machine as it is, then with a load
# of our own beside it that comes and goes (a spinning shell busy 3 s, idle 2 s, started and ended
# here by its process id), on 1 and 2 threads. Rows into out/bench/results.csv (bench "ab").
# Usage: sh bench/ab_load.sh [bench_isph arguments, e.g. nlayers=40 steps=15]
set -e
b=out/build/bench/bench_isph
make -s $b
echo "== $(date -u) load $(cut -d' ' -f1-3 /proc/loadavg)"
nice $b ab=self label=as-is "$@"
echo "== $(date -u) load $(cut -d' ' -f1-3 /proc/loadavg)"
nice sh -c 'while :; do timeout 3 sh -c "while :; do :; done"; sleep 2; done' &
spin=$!
trap 'kill $spin 2>/dev/null; true' EXIT  # its last busy spell ends by its timeout (3 s)
nice $b ab=self label=on-off "$@"
echo "== $(date -u) load $(cut -d' ' -f1-3 /proc/loadavg)"
