# The 2D step's clot against the measured band (reads doc/bfs_clot.csv, the runs of doc/bfs_clot.md;
# writes out/bench/bfs_clot.png, doc/bfs_clot.png is its copy for README). Band: Yang et al. 2021, bovine.
set datafile separator ","
set terminal pngcairo size 1150,420 font ",10"
set output "out/bench/bfs_clot.png"
set multiplot layout 1,2 title "Planar 2D step, k_{in} = 2 k_{crit}, C_{bp}* = 1e7 /ml, {/Symbol F} = 1e5: the clot attached to the step face"
set grid
set xlabel "t [s] (trigger at 0.75 s)"
set key off
set xrange [0.75:2.3]
set lmargin at screen 0.06
set rmargin at screen 0.40
set ylabel "length [mm]"
set yrange [0:30]
set object 1 rect from 0.75,16.8 to 2.3,19.4 fc rgb "#d0e8d0" fs solid 0.6 behind
c(r, d) = "< awk -F, '$1==\"" . r . "\" && $2==\"" . d . "\"' doc/bfs_clot.csv"
plot c("k2", "5e-4") u 5:8 w lp pt 7 t "near face, SSR<10, 0.5 mm", \
     c("k2a15s5", "5e-4") u 5:8 w lp pt 5 t "near face, SSR<5, 0.5 mm", \
     c("e3", "5e-4") u 5:8 w lp pt 9 t "everywhere, SSR<3, 0.5 mm", \
     c("fe3", "4.1667e-4") u 5:8 w lp pt 8 dt 2 t "everywhere, SSR<3, 0.42 mm", \
     c("fr5", "5e-4") u 5:8 w lp pt 11 t "clot surface, SSR<5, 0.5 mm", \
     c("gfr5", "4.1667e-4") u 5:8 w lp pt 10 dt 2 t "clot surface, SSR<5, 0.42 mm", \
     c("fr2", "5e-4") u 5:8 w lp pt 13 t "clot surface, SSR<2, 0.5 mm", \
     c("sr2", "5e-4") u 5:8 w lp pt 4 t "step clot's surface, SSR<2, 0.5 mm", \
     c("ur2", "4.1667e-4") u 5:8 w lp pt 6 dt 2 t "step clot's surface, SSR<2, 0.42 mm"
set lmargin at screen 0.47
set rmargin at screen 0.75
set ylabel "height [mm]"
set yrange [0:6]
unset object 1
set key outside right font ",8"
set object 2 rect from 0.75,2.56 to 2.3,2.64 fc rgb "#d0e8d0" fs solid 0.6 behind
plot c("k2", "5e-4") u 5:9 w lp pt 7 t "near face, SSR<10, 0.5 mm", \
     c("k2a15s5", "5e-4") u 5:9 w lp pt 5 t "near face, SSR<5, 0.5 mm", \
     c("e3", "5e-4") u 5:9 w lp pt 9 t "everywhere, SSR<3, 0.5 mm", \
     c("fe3", "4.1667e-4") u 5:9 w lp pt 8 dt 2 t "everywhere, SSR<3, 0.42 mm", \
     c("fr5", "5e-4") u 5:9 w lp pt 11 t "clot surface, SSR<5, 0.5 mm", \
     c("gfr5", "4.1667e-4") u 5:9 w lp pt 10 dt 2 t "clot surface, SSR<5, 0.42 mm", \
     c("fr2", "5e-4") u 5:9 w lp pt 13 t "clot surface, SSR<2, 0.5 mm", \
     c("sr2", "5e-4") u 5:9 w lp pt 4 t "step clot's surface, SSR<2, 0.5 mm", \
     c("ur2", "4.1667e-4") u 5:9 w lp pt 6 dt 2 t "step clot's surface, SSR<2, 0.42 mm"
unset multiplot
