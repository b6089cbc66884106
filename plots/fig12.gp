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
# Footprints: a sole rectangle centred where each foot stood or landed.
plot dir.'/steps.csv' using 7:8:($10/2):($11/2) with boxxyerror fs transparent solid 0.25 lc rgb '#555555' title 'footprints', \
     dir.'/log.csv' using 'com_x':'com_y' with lines lw 2 lc rgb '#d62728' title 'CoM'

set title '(b) swing foot in the sagittal plane'
set size noratio
set xlabel 'x (m)'
set ylabel 'z (m)'
set yrange [0:*]
plot dir.'/log.csv' using 'swing_x':'swing_z' with lines lw 2 lc rgb '#1f77b4' title 'swing foot (sole centre)'
unset multiplot
