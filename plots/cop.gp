# The CoP and the three desired-CoP indicators against time, with the
# stepping phases as bands; and l, k against time.
# Use: gnuplot -e "dir='RUN'; ext='png'" plots/cop.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 1000,800 dynamic font 'Sans,11'; \
else set terminal pngcairo size 1000,800 font 'Sans,10'
set output dir.'/cop.'.ext
set datafile separator ','
set key outside right
set grid
set multiplot layout 3,1
# The same plot area in every panel, whatever its legend's width.
set lmargin at screen 0.08
set rmargin at screen 0.84
phase(s) = (s eq 'preparatory') ? 1 : (s eq 'lifting') ? 2 : (s eq 'landing') ? 3 : 0
band(s, n) = (phase(s) == n) ? 1 : NaN
set style fill transparent solid 0.15 noborder
# The indicators' gains, as the run's controller.yaml has them (mstep plot
# passes them); the same colour for each quantity in every panel.
if (!exists("trigger_title")) trigger_title = 'trigger'
if (!exists("lift_title")) lift_title = 'lift'
if (!exists("target_title")) target_title = 'target'
c_cop = '#1f77b4'; c_trigger = '#d62728'; c_lift = '#17becf'; c_target = '#8c564b'

# The band height spans the plotted quantities.
stats dir.'/log.csv' using 'p_target_x' nooutput
lo = STATS_min; hi = STATS_max
stats dir.'/log.csv' using 'cop_x' nooutput
lo = (STATS_min < lo) ? STATS_min : lo; hi = (STATS_max > hi) ? STATS_max : hi
lo = lo - 0.05; hi = hi + 0.05
set yrange [lo:hi]
set title 'CoP and desired-CoP indicators, x (forward)'
set ylabel 'x (m)'
plot dir.'/log.csv' using 'time':(band(strcol('phase'),1)*hi):(lo) with filledcurves lc rgb '#2ca02c' title 'preparatory', \
     '' using 'time':(band(strcol('phase'),2)*hi):(lo) with filledcurves lc rgb '#ff7f0e' title 'lifting', \
     '' using 'time':(band(strcol('phase'),3)*hi):(lo) with filledcurves lc rgb '#9467bd' title 'landing', \
     '' using 'time':'cop_x' with lines lw 2 lc rgb c_cop title 'CoP', \
     '' using 'time':'p_trigger_x' with lines lc rgb c_trigger title trigger_title, \
     '' using 'time':'p_lift_x' with lines lc rgb c_lift title lift_title, \
     '' using 'time':'p_target_x' with lines lc rgb c_target title target_title, \
     '' using 'time':'com_x' with lines dt 2 lc rgb 'black' title 'CoM'
set yrange [*:*]
set title 'y (left)'
set ylabel 'y (m)'
plot dir.'/log.csv' using 'time':'cop_y' with lines lw 2 lc rgb c_cop title 'CoP', \
     '' using 'time':'p_trigger_y' with lines lc rgb c_trigger title 'trigger', \
     '' using 'time':'p_lift_y' with lines lc rgb c_lift title 'lift', \
     '' using 'time':'p_target_y' with lines lc rgb c_target title 'target', \
     '' using 'time':'com_y' with lines dt 2 lc rgb 'black' title 'CoM'
set title 'linear momentum l and angular momentum k'
set xlabel 'time (s)'
set ylabel 'kg m/s, kg m²/s'
plot dir.'/log.csv' using 'time':'l_x' with lines title 'l_x', \
     '' using 'time':'l_y' with lines title 'l_y', \
     '' using 'time':'k_x' with lines title 'k_x', \
     '' using 'time':'k_y' with lines title 'k_y', \
     '' using 'time':'k_z' with lines title 'k_z'
unset multiplot
