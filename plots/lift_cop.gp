# The paper's Fig. 5 analogue: each foot's CoP at the instant of lift, as
# measured from MuJoCo's contacts (filled) and as planned (open), in the
# foot's frame (forward x, left y) about the sole centre, on the sole outline.
# Use: gnuplot -e "dir='RUN'; ext='png'" plots/lift_cop.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 600,500 dynamic font 'Sans,11'; \
else set terminal pngcairo size 600,500 font 'Sans,10'
set output dir.'/lift_cop.'.ext
set datafile separator ','
stats dir.'/steps.csv' using 'sole_length' nooutput
L = STATS_max
stats dir.'/steps.csv' using 'sole_width' nooutput
W = STATS_max
set object 1 rect from -L/2,-W/2 to L/2,W/2 fs empty border lc rgb 'black' lw 2
set size ratio -1
set xrange [-L/2-0.03:L/2+0.03]
set yrange [-W/2-0.05:W/2+0.05]
set grid
set key top left box opaque
set title 'CoP of each foot at the instant of lift (sole outline)'
set xlabel 'x in the foot frame (m, toe +)'
set ylabel 'y (m, left +)'
plot dir.'/steps.csv' using 'left_cop_measured_x':'left_cop_measured_y' with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'left foot, measured', \
     '' using 'right_cop_measured_x':'right_cop_measured_y' with points pt 5 ps 1.5 lc rgb '#d62728' title 'right foot, measured', \
     '' using 'left_cop_x':'left_cop_y' with points pt 6 ps 1.5 lc rgb '#1f77b4' title 'left foot, planned', \
     '' using 'right_cop_x':'right_cop_y' with points pt 4 ps 1.5 lc rgb '#d62728' title 'right foot, planned'
