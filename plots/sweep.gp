# A push sweep (mstep sweep): the first step's length against the push force
# (the paper's Fig. 9 as a curve), and which pushes the robot survived.
# Use: gnuplot -e "dir='SWEEP'; ext='png'" plots/sweep.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 800,500 dynamic font 'Sans,11'; \
else set terminal pngcairo size 800,500 font 'Sans,10'
set output dir.'/sweep.'.ext
set datafile separator ','
set grid
set key top left box opaque
set xlabel 'push force (N), held for the sweep duration'
set ylabel 'first step length (m)'
set y2label 'steps taken'
set y2tics
set ytics nomirror
plot dir.'/sweep.csv' using 'force':(column('recovered') == 1 ? column('first_step_length') : NaN) with linespoints pt 7 lw 2 lc rgb '#2ca02c' title 'recovered: first step length', \
     '' using 'force':(column('recovered') == 1 ? NaN : column('first_step_length')) with points pt 2 ps 1.5 lc rgb '#d62728' title 'fell', \
     '' using 'force':'steps' axes x1y2 with steps lc rgb '#7f7f7f' dt 2 title 'steps taken'
