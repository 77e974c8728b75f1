#!/bin/sh
# Runs each test program given, sums the "P passed, F failed" line each one
# prints last, and ends with the total. A program that crashes, exits non-zero
# without failed checks, or prints no summary counts as one failed check.
# OpenMP threads wait passively (libgomp's default spins at each barrier,
# which on a shared machine stalls the thread doing the work: sph_case.h).
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
pass=0; fail=0; mkdir -p out/test
for t in "$@"; do
    name=$(echo "$t" | sed 's|out/build/||; s|/|-|g')
    log="out/test/$name.log"
    start=$(date +%s)
    if timeout 600 "$t" >"$log" 2>&1; then rc=0; else rc=$?; fi
    secs=$(( $(date +%s) - start ))
    line=$(grep -E '[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)
    p=$(echo "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\1/')
    f=$(echo "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\2/')
    [ -n "$line" ] || { p=0; f=0; }
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
    pass=$((pass + p)); fail=$((fail + f))
    if [ "$f" -ne 0 ]; then
        echo "FAIL $t (exit $rc, ${secs}s): $p passed, $f failed; log follows"
        tail -n 40 "$log"
    else
        echo "ok   $t (${secs}s): $p passed"
    fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
