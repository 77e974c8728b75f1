# The 3D step's spacing ladder (doc/bfs3d.md, last section): x_R and the u_x field's RMS against the
# finite-difference reference, against dx. Data: doc/bfs3d_ladder.csv. Run: gnuplot bench/bfs3d_ladder.gp
set terminal pngcairo size 1000,420 font ",10"
set output 'doc/bfs3d_ladder.png'
set datafile separator ','
set multiplot layout 1,2
set xlabel 'dx [mm]'
set xrange [0.7:1.3]
set key top left
set ylabel 'reattachment x_R [mm]'
set yrange [0:100]
set object 1 rect from 0.7,56.2 to 1.3,61 fc rgb '#cce5cc' fs solid 0.6 noborder behind
set label 1 'finite-difference reference 56 - 61 mm' at 0.72,63
set arrow 1 from 0.7,17 to 1.3,17 nohead dt 2 lc rgb 'red'
set label 2 "thesis's 17 mm" at 1.1,21 tc rgb 'red'
plot 'doc/bfs3d_ladder.csv' every ::1 using 1:3:4 with yerrorlines pt 7 lw 2 title 'SPH, mean +- sd of 1 - 3 s'
unset object 1; unset label 1; unset arrow 1; unset label 2
set ylabel 'RMS of time-mean u_x against the reference [m/s]'
set logscale y
set yrange [0.003:0.1]
set key top left
plot 'doc/bfs3d_ladder.csv' every ::1 using 1:5 with linespoints pt 7 lw 2 title '8 mm past the step', \
     '' every ::1 using 1:6 with linespoints pt 5 lw 2 title '30 mm', \
     '' every ::1 using 1:7 with linespoints pt 9 lw 2 title '70 mm'
unset multiplot
