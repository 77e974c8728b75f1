# Driven box centre-line profiles against Ghia, Ghia & Shin (1982):
# gnuplot bench/driven_box.gp (reads doc/driven_box_profiles.csv, writes out/bench/driven_box.png;
# doc/driven_box.png is its copy for README)
set datafile separator ","
set terminal pngcairo size 1100,480 font ",10"
set output "out/bench/driven_box.png"
set multiplot layout 1,2
f = "doc/driven_box_profiles.csv"
sel(re,nx,h,c,p) = (strcol(1) eq re && strcol(2) eq nx && strcol(3) eq h && strcol(5) eq c && strcol(7) eq p)
set title "u(y) / U on x = L/2"
set xlabel "u / U"; set ylabel "y / L"; set key bottom right
plot f u (sel("100","60","1.3","1","u") ? $9 : 1/0):8 w lp pt 6 t "Re 100, 60 across, h 1.3 dx", \
     f u (sel("100","30","1.3","1","u") ? $9 : 1/0):8 w lp pt 4 t "Re 100, 30 across", \
     f u (sel("1000","60","1.3","1","u") ? $9 : 1/0):8 w lp pt 8 t "Re 1000, 60 across", \
     f u (sel("100","60","1.3","1","u") ? $10 : 1/0):8 w p pt 7 ps 1.2 lc rgb "black" t "Ghia Re 100", \
     f u (sel("1000","60","1.3","1","u") ? $10 : 1/0):8 w p pt 5 ps 1.2 lc rgb "red" t "Ghia Re 1000"
set title "v(x) / U on y = L/2"
set xlabel "x / L"; set ylabel "v / U"; set key bottom left
plot f u 8:(sel("100","60","1.3","1","v") ? $9 : 1/0) w lp pt 6 t "Re 100, 60 across", \
     f u 8:(sel("100","30","1.3","1","v") ? $9 : 1/0) w lp pt 4 t "Re 100, 30 across", \
     f u 8:(sel("1000","60","1.3","1","v") ? $9 : 1/0) w lp pt 8 t "Re 1000, 60 across", \
     f u 8:(sel("100","60","1.3","1","v") ? $10 : 1/0) w p pt 7 ps 1.2 lc rgb "black" t "Ghia Re 100", \
     f u 8:(sel("1000","60","1.3","1","v") ? $10 : 1/0) w p pt 5 ps 1.2 lc rgb "red" t "Ghia Re 1000"
unset multiplot
