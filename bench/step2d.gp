# 2D backward-facing step: reattachment error against CPU time (reads doc/step2d.csv, written by
# bench/step2d.sh, hours on 2 cores; writes out/bench/step2d.png, doc/step2d.png is its copy for README)
set datafile separator ","
set terminal pngcairo size 700,450 font ",10"
set output "out/bench/step2d.png"
set logscale xy
set grid
set key top right
set xlabel "CPU time [s], 1 thread"
set ylabel "|x_r / S - Erturk 2008| / Erturk [%]"
set title "2D step, expansion 2, S = 5 / 8 / 10 dx, to 40 (Re 100) / 80 (Re 400) H/U"
plot "< grep '^step2d Re 100,h/dx=1.3,' doc/step2d.csv" u 15:4 w lp pt 7 t "Re 100, h = 1.3 dx", \
     "< grep '^step2d Re 100,h/dx=1.5,' doc/step2d.csv" u 15:4 w lp pt 5 t "Re 100, h = 1.5 dx", \
     "< grep '^step2d Re 400,h/dx=1.3,' doc/step2d.csv" u 15:4 w lp pt 9 t "Re 400, h = 1.3 dx", \
     "< grep '^step2d Re 400,h/dx=1.5,' doc/step2d.csv" u 15:4 w lp pt 11 t "Re 400, h = 1.5 dx"
