#!/bin/sh
# Chart of examples/injury_pipe.c's mid-plane slices (needs gnuplot): the
# axial velocity on the particles of the plane |z| < dx/2 at the end of each
# model's run (out/injury_pipe/slice_<model>.csv), solid or activated
# particles ringed in black; the injured patch is on the wall y = -R for
# L/3 < x < 2L/3.
# usage: sh examples/injury_pipe_plot.sh [run folder (out/injury_pipe)] [doc]
set -e
dir=${1:-out/injury_pipe}
doc=${2:-doc}
command -v gnuplot >/dev/null || { echo "injury_pipe_plot: gnuplot not installed"; exit 1; }
mkdir -p "$doc"
plots=""
for m in none viscous aggregation thrombus; do
    [ -f "$dir/slice_$m.csv" ] && plots="$plots $m"
done
[ -n "$plots" ] || { echo "injury_pipe_plot: no slices in $dir (run out/bin/injury_pipe model=...)"; exit 1; }
{
    echo 'set terminal pngcairo size 1100,560 font ",10"'
    echo "set output \"$doc/injury_pipe.png\""
    echo 'set datafile separator ","'
    echo 'set multiplot layout 2,2 title "injured pipe (thesis 4.3): axial velocity [m/s] in the mid plane at the end of the run"'
    echo 'set size ratio -1; set xrange [0:50]; set yrange [-12.5:12.5]; set cbrange [0:0.42]'
    echo 'set xlabel "x [mm]"; set ylabel "y [mm]"; set palette rgbformulae 33,13,10'
    echo 'set object 1 rect from 16.7,-13.5 to 33.3,-12.5 fc rgb "red" fs solid noborder'
    for m in $plots; do
        echo "set title \"$m\""
        echo "plot \"$dir/slice_$m.csv\" skip 1 u (\$1*1e3):(\$2*1e3):3 w p pt 7 ps 0.9 lc palette notitle, \\"
        echo "     \"\" skip 1 u (\$1*1e3):(\$4 > 0 ? \$2*1e3 : 1/0) w p pt 6 ps 1.0 lc rgb \"black\" notitle"
    done
    echo 'unset multiplot'
} | gnuplot
echo "injury_pipe_plot: wrote $doc/injury_pipe.png"
