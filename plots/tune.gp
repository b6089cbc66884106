# mstep tune: the largest push recovered at each heading, with the robot's own
# gains (before) and with the choice (after), on the tuning pushes and on the
# held-out ones, as polar plots in the robot's frame (0 deg forward, up the
# page; 90 deg its left).
# Use: gnuplot -e "dir='TUNE'; ext='png'" plots/tune.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 1200,640 dynamic font 'Sans,11'; \
else set terminal pngcairo size 1200,640 font 'Sans,10'
set output dir.'/tune.'.ext
set datafile separator ','
rmax = 0
do for [f in 'tuning_before tuning_after held_out_before held_out_after'] {
  stats dir.'/'.f.'/envelope.csv' using 'stepping' nooutput
  rmax = STATS_max > rmax ? STATS_max : rmax
}
rmax = rmax > 0 ? rmax * 1.15 : 100
set polar
set angles degrees
set theta top counterclockwise
set size square
unset xtics
unset ytics
unset border
set rrange [0:rmax]
set rtics auto
set grid polar 45
set ttics 0,45 format '%g°'
set key bottom right box opaque
set multiplot layout 1,2 title "largest push recovered (N), every weaker one too: the robot's own gains and the choice"
do for [set_name in 'tuning held_out'] {
  set title (set_name eq 'tuning' ? 'tuning pushes' : 'held-out pushes')
  plot dir.'/'.set_name.'_before/envelope.csv' using 'heading_deg':'stepping' with filledcurves closed fs transparent solid 0.2 lc rgb '#1f77b4' notitle, \
       '' using 'heading_deg':'stepping' with points pt 5 ps 1.0 lc rgb '#1f77b4' title 'its own gains', \
       dir.'/'.set_name.'_after/envelope.csv' using 'heading_deg':'stepping' with filledcurves closed fs transparent solid 0.2 lc rgb '#2ca02c' notitle, \
       '' using 'heading_deg':'stepping' with points pt 7 ps 1.2 lc rgb '#2ca02c' title 'with the choice'
}
unset multiplot
