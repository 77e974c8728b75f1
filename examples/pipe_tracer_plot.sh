#!/bin/sh
# Charts of examples/pipe_tracer.c's output (needs gnuplot):
#   <doc>/pipe_tracer_probe.png     species, tracer and speed at the probe P
#                                   over time (probe.csv)
#   <doc>/pipe_tracer_thrombin.png  thrombin on the particles of the mid
#                                   plane |z| < dx at t = 0, 0.1, ..., 0.4 s
#                                   (the slice_NNNN.csv nearest each time)
# usage: sh examples/pipe_tracer_plot.sh [run folder (out/pipe_tracer)] [doc]
set -e
dir=${1:-out/pipe_tracer}
doc=${2:-doc}
command -v gnuplot >/dev/null || { echo "pipe_tracer_plot: gnuplot not installed"; exit 1; }
[ -f "$dir/probe.csv" ] || { echo "pipe_tracer_plot: no $dir/probe.csv (run out/bin/pipe_tracer)"; exit 1; }
mkdir -p "$doc"
# inflow values (sph_species.h c_inflow, Table 2): pt 1.4e-3, fg 7e-3 mol/m^3,
# rp 2e14, ap 1e13 PLT/m^3
gnuplot <<EOF
set terminal pngcairo size 900,800 font ",11"
set output "$doc/pipe_tracer_probe.png"
set datafile separator ","
set key autotitle columnhead
set multiplot layout 2,1 title "pipe tracer (thesis 4.1.1): species at P (10 mm from the inlet, 3.64 mm off the axis)"
set xrange [0:*]
set ylabel "value / inflow value"
set yrange [-0.05:1.15]
set key bottom right
plot "$dir/probe.csv" u 1:9 w l lw 3 lc rgb "black" t "tracer", \
     "" u 1:(\$2/1.4e-3) w l lw 2 t "pt / 1400 nM", \
     "" u 1:(\$4/7e-3) w l lw 2 dt 2 t "fg / 7000 nM", \
     "" u 1:(\$6/2e14) w l lw 2 t "rp / 2e8 per ml", \
     "" u 1:(\$7/1e13) w l lw 2 dt 3 t "ap / 1e7 per ml", \
     "" u 1:(sqrt(\$10**2+\$11**2+\$12**2)/0.32) w l lw 1 lc rgb "gray" t "|u| / 0.32 m/s"
set xlabel "t [s]"
set ylabel "thrombin, fibrin [nM]"
set y2label "bound platelets [per ml]"
set yrange [0:*]
set y2range [0:*]
set ytics nomirror
set y2tics
set key top left
plot "$dir/probe.csv" u 1:(\$3*1e6) w l lw 2 lc rgb "red" t "th", \
     "" u 1:(\$5*1e6) w l lw 2 lc rgb "blue" t "fi", \
     "" u 1:(\$8*1e-6) axes x1y2 w l lw 2 lc rgb "dark-green" t "bp (right axis)"
unset multiplot
EOF
# slice nearest each time
files=""
for t in 0 0.1 0.2 0.3 0.4; do
    best=$(for f in "$dir"/slice_*.csv; do
        sed -n 1p "$f" | awk -v f="$f" -v t="$t" '{d = $4 - t; if (d < 0) d = -d; print d, $4, f}'
    done | sort -g | head -n 1)
    files="$files $(echo "$best" | cut -d' ' -f3):$(echo "$best" | cut -d' ' -f2)"
done
{
    echo 'set terminal pngcairo size 1000,1150 font ",10"'
    echo "set output \"$doc/pipe_tracer_thrombin.png\""
    echo 'set datafile separator ","'
    echo 'set multiplot layout 5,1 title "thrombin [nM] in the mid plane |z| < dx (flow from left to right)"'
    echo 'set size ratio -1'
    echo 'set xrange [0:37.5]; set yrange [-5.2:5.2]; set cbrange [0:0.7]'
    echo 'set palette rgbformulae 22,13,-31'
    echo 'set ylabel "y [mm]"; unset key'
    for ft in $files; do
        f=${ft%:*}; t=${ft#*:}
        echo "set title \"t = $t s\""
        echo "plot \"$f\" u (\$1*1e3):(\$2*1e3):(\$6*1e6) skip 2 w p pt 7 ps 0.35 lc palette"
    done
    echo 'unset multiplot'
} | gnuplot
echo "pipe_tracer_plot: wrote $doc/pipe_tracer_probe.png and $doc/pipe_tracer_thrombin.png"
