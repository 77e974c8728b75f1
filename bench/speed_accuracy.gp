# Error against wall time, one line per method (make bench draws it). The
# lower panels are the measured runs of doc/step2d.csv (bench/step2d.sh,
# hours) and of doc/driven_box.md (CPU s = ms/step x steps), not re-run.
$box << EOD
# across h_dx cpu_s u_rms_percent  (Re 100, to 30 L/U, against Ghia et al. 1982)
30 1.3 18.3 0.44
60 1.3 163.7 0.28
30 1.5 20.1 0.54
60 1.5 188.0 0.36
EOD
$dsph << EOD
0.61,2.56
3.19,1.48
19.9,1.05
EOD
set datafile separator ","
set terminal pngcairo size 1100,900 font ",10"
set output "out/bench/speed_accuracy.png"
set multiplot layout 2,2
set logscale xy
set grid
set key bottom left
set xlabel "wall time [s], 2 threads"
set ylabel "L2 error of u(y) at t = 1 s [%]"
set title "2D Poiseuille, 10 / 20 / 40 across"
plot "< grep '^poiseuille,normalised h=1.41,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 7 t "normalised, h=1.41dx", \
     "< grep '^poiseuille,raw Morris h=1.41,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 5 t "raw Morris, h=1.41dx", \
     "< grep '^poiseuille,normalised h=1.5,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 9 t "normalised, h=1.5dx", \
     "< grep '^poiseuille,normalised tol=1e-3,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 11 t "normalised, CG tol 1e-3", \
     $dsph u 1:2 w p pt 2 ps 2 lc rgb "black" t "DualSPHysics 5.4 mDBC (quoted)"
set ylabel "|KE decay rate / analytic - 1| [%]"
set title "2D Taylor-Green, Re 100, to t = 1 s, nx = 25 / 50 / 100"
plot "< grep '^taylor_green,Xu,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 7 t "Xu shifting", \
     "< grep '^taylor_green,Lind A=2,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 5 t "Lind shifting, A = 2", \
     "< grep '^taylor_green,none,' out/bench/speed_accuracy.csv" u 5:4 w lp pt 9 t "no shifting"
set datafile separator ","
set xlabel "CPU time [s], 1 thread"
set ylabel "|x_r / S - Erturk 2008| / Erturk [%]"
set title "2D step (expansion 2), S = 5 / 8 / 10 dx"
plot "< grep '^step2d Re 100,h/dx=1.3,' doc/step2d.csv" u 15:4 w lp pt 7 t "Re 100, h = 1.3 dx", \
     "< grep '^step2d Re 100,h/dx=1.5,' doc/step2d.csv" u 15:4 w lp pt 5 t "Re 100, h = 1.5 dx", \
     "< grep '^step2d Re 400,h/dx=1.3,' doc/step2d.csv" u 15:4 w lp pt 9 t "Re 400, h = 1.3 dx", \
     "< grep '^step2d Re 400,h/dx=1.5,' doc/step2d.csv" u 15:4 w lp pt 11 t "Re 400, h = 1.5 dx"
set datafile separator whitespace
set ylabel "rms error of u on x = L/2 against Ghia [% of U]"
set title "Driven box, Re 100, 30 / 60 across, to 30 L/U"
plot $box u ($2 == 1.3 ? $3 : 1/0):4 w lp pt 7 t "h = 1.3 dx", \
     $box u ($2 == 1.5 ? $3 : 1/0):4 w lp pt 5 t "h = 1.5 dx"
unset multiplot
