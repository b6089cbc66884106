# The paper's Fig. 12 from a run folder: (a) the CoM path seen from the top,
# with the footprints where the feet stood and landed; (b) the swing foot's
# path in the sagittal plane.  Use: gnuplot -e "dir='RUN'; ext='png'" plots/fig12.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 1000,460 dynamic font 'Sans,11'; \
else set terminal pngcairo size 1000,460 font 'Sans,10'
set output dir.'/fig12.'.ext
set datafile separator ','
set key top left box opaque
set multiplot layout 1,2

set title '(a) CoM path from the top, footprints'
set xlabel 'x (m, forward)'
set ylabel 'y (m, left)'
set size ratio -1
set grid
# One tic step on both axes, from the larger extent: with equal scales, a
# narrow path would otherwise get tics too dense to read.
stats dir.'/log.csv' using 'com_x':'com_y' name 'C' nooutput
stats dir.'/steps.csv' using 7:8 name 'S' nooutput
span = C_max_x - C_min_x
if (C_max_y - C_min_y > span) span = C_max_y - C_min_y
if (S_max_x - S_min_x > span) span = S_max_x - S_min_x
if (S_max_y - S_min_y > span) span = S_max_y - S_min_y
tic = (span < 0.6) ? 0.1 : (span < 1.5) ? 0.25 : (span < 3) ? 0.5 : 1.0
set xtics tic
set ytics tic
# Footprints: a sole rectangle centred where each foot stood or landed.
plot dir.'/steps.csv' using 7:8:($10/2):($11/2) with boxxyerror fs transparent solid 0.25 lc rgb '#555555' title 'footprints', \
     dir.'/log.csv' using 'com_x':'com_y' with lines lw 2 lc rgb '#d62728' title 'CoM'

set title '(b) swing foot in the sagittal plane'
set size noratio
set xtics autofreq
set ytics autofreq
set xlabel 'x (m)'
set ylabel 'z (m)'
set yrange [0:*]
# A log column's value, or NaN where it is empty (no foot swings): NaN breaks
# the line, so separate swings are not joined.
swing(c) = strlen(strcol(c)) > 0 ? column(c) : NaN
stats dir.'/log.csv' using (swing('swing_x') == swing('swing_x') ? 1 : 0) name 'W' nooutput
if (W_sum > 0) {
  plot dir.'/log.csv' using (swing('swing_x')):(swing('swing_z')) with lines lw 2 lc rgb '#1f77b4' title 'swing foot (sole centre)'
} else {
  set xrange [-0.5:0.5]
  set yrange [0:0.2]
  set label 1 'no step taken' at graph 0.5,0.5 center
  unset key
  plot NaN notitle
}
unset multiplot
