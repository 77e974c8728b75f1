#!/bin/sh
# The planar step's reattachment against wall time (doc/step2d.md): runs
# bench_step2d over Re 100 and 400, ny 10, 16, 20 (S = 5, 8, 10 dx) and
# h/dx 1.3 and 1.5 (about 55 min of CPU in all; Re 400 at ny 20 about
# 12 min each), one thread each, and writes out/bench/step2d.csv with
# case,method,resolution,error_percent,wall_s (the speed_accuracy.csv
# columns; error = |x_r / ref - 1|) then Re,xr_S,xr_prev_S,xr2_S (the
# second layer's),ref_S,cpu_s. Re 100: 40 H/U, outlet 10 H; Re 400: 80 H/U,
# outlet 12 H.
set -e
b=out/build/bench/bench_step2d
make -s $b
out=out/bench/step2d.csv
mkdir -p out/bench
echo "case,method,resolution,error_percent,wall_s,Re,xr_S,xr_prev_S,xr2_S,ref_S,cpu_s" > $out
export OMP_NUM_THREADS=1
for re in 100 400; do
  for ny in 10 16 20; do
    for h in 1.3 1.5; do
      if [ $re = 100 ]; then t=40; l2=10; else t=80; l2=12; fi
      line=$(nice $b ny=$ny re=$re h_dx=$h t=$t l2=$l2 | grep '^step2d ')
      xr=$(echo "$line" | sed -E 's/.*x_r\/S ([0-9.]+) .*/\1/')
      xp=$(echo "$line" | sed -E 's/.*quarter before ([0-9.]+);.*/\1/')
      x2=$(echo "$line" | sed -E 's/.*second layer ([0-9.]+);.*/\1/')
      ref=$(echo "$line" | sed -E 's/.*Erturk ([0-9.]+)\).*/\1/')
      wt=$(echo "$line" | sed -E 's/.*wall ([0-9.]+) s.*/\1/')
      ct=$(echo "$line" | sed -E 's/.*cpu ([0-9.]+) s.*/\1/')
      err=$(awk -v a=$xr -v b=$ref 'BEGIN { e = 100 * (a / b - 1); printf "%.2f", e < 0 ? -e : e }')
      echo "step2d Re $re,h/dx=$h,$ny,$err,$wt,$re,$xr,$xp,$x2,$ref,$ct" >> $out
      echo "$line"
    done
  done
done
