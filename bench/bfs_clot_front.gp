# The 2D step's clot with Phi = 1e3 on the step clot's surface (front=2, SSR < 5) for three C_bp*:
# length and height against the measured band, and the solid outside the step clot (the second clot).
# Reads doc/bfs_clot.csv (runs ph3, cb2 + cb2L (its 10 s run past 4 s), cb5, fb2 of doc/bfs_clot.md); writes out/bench/bfs_clot_front.png,
# doc/bfs_clot_front.png is its copy for README. Band: Yang et al. 2021, bovine.
set datafile separator ","
set terminal pngcairo size 1250,400 font ",10"
set output "out/bench/bfs_clot_front.png"
set multiplot layout 1,3 title "Planar 2D step, k_{in} = 2 k_{crit}, {/Symbol F} = 1e3 on the step clot's surface where SSR < 5 1/s"
set grid
set xlabel "t [s] (trigger at 0.75 s)"
set xrange [0.75:10]
c(r) = "< awk -F, '$1==\"" . r . "\"' doc/bfs_clot.csv"
set key top left font ",8"
set ylabel "step clot length [mm]"
set yrange [0:100]
set object 1 rect from 0.75,16.8 to 10,19.4 fc rgb "#d0e8d0" fs solid 0.6 behind
plot c("ph3") u 5:8 w lp pt 7 lc 1 t "C_{bp}* 1e7, 0.5 mm", c("cb2L") u 5:8 w lp pt 5 lc 2 notitle, \
     c("cb2") u 5:8 w lp pt 5 lc 2 t "2e7, 0.5 mm", \
     c("fb2") u 5:8 w lp pt 4 dt 2 lc 3 t "2e7, 0.42 mm", \
     c("cb5") u 5:8 w lp pt 9 lc 4 t "5e7, 0.5 mm"
unset object 1
set ylabel "step clot height [mm]"
set yrange [2:3]
set object 2 rect from 0.75,2.56 to 10,2.64 fc rgb "#d0e8d0" fs solid 0.6 behind
plot c("ph3") u 5:9 w lp pt 7 lc 1 t "C_{bp}* 1e7, 0.5 mm", c("cb2L") u 5:9 w lp pt 5 lc 2 notitle, \
     c("cb2") u 5:9 w lp pt 5 lc 2 t "2e7, 0.5 mm", \
     c("fb2") u 5:9 w lp pt 4 dt 2 lc 3 t "2e7, 0.42 mm", \
     c("cb5") u 5:9 w lp pt 9 lc 4 t "5e7, 0.5 mm"
unset object 2
set ylabel "solid particles outside the step clot"
set yrange [0:*]
plot c("ph3") u 5:($6-$7) w lp pt 7 lc 1 t "C_{bp}* 1e7, 0.5 mm", c("cb2L") u 5:($6-$7) w lp pt 5 lc 2 notitle, \
     c("cb2") u 5:($6-$7) w lp pt 5 lc 2 t "2e7, 0.5 mm", \
     c("fb2") u 5:($6-$7) w lp pt 4 dt 2 lc 3 t "2e7, 0.42 mm", \
     c("cb5") u 5:($6-$7) w lp pt 9 lc 4 t "5e7, 0.5 mm"
unset multiplot
