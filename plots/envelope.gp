# A push-recovery envelope (mstep sweep --headings ...): for each heading, the
# largest force recovered with every weaker one, with stepping and with
# postural balance alone, as a polar plot in the robot's frame (0 deg forward,
# up the page; 90 deg its left).
# Use: gnuplot -e "dir='SWEEP'; ext='png'; has_postural=0" plots/envelope.gp
if (!exists("ext")) ext = 'png'
if (ext eq 'svg') set terminal svg size 700,700 dynamic font 'Sans,11'; \
else set terminal pngcairo size 700,700 font 'Sans,10'
set output dir.'/envelope.'.ext
set datafile separator ','
# has_stepping, has_postural: which modes the sweep ran (mstep sets them).
if (!exists("has_stepping")) has_stepping = 1
if (!exists("has_postural")) has_postural = 1
# top: the largest limit (mstep passes it; 0 where nothing was recovered, and
# every field of envelope.csv is then empty, which stats cannot read).
if (!exists("top")) { \
  top = 0; \
  if (has_stepping) { stats dir.'/envelope.csv' using 'stepping' nooutput; top = STATS_max }; \
  if (has_postural) { stats dir.'/envelope.csv' using 'postural' nooutput; top = STATS_max > top ? STATS_max : top } \
}
rmax = top > 0 ? top * 1.15 : 100
set xrange [-rmax:rmax]
set yrange [-rmax:rmax]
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
set title "largest push recovered (N), every weaker one too\nheading in the robot's frame: 0° forward (up), 90° its left"
stepping_area = "'".dir."/envelope.csv' using 'heading_deg':'stepping' with filledcurves closed fs transparent solid 0.25 lc rgb '#2ca02c' notitle, '' using 'heading_deg':'stepping' with points pt 7 ps 1.2 lc rgb '#2ca02c' title 'with reactive stepping'"
postural_area = "'".dir."/envelope.csv' using 'heading_deg':'postural' with filledcurves closed fs transparent solid 0.25 lc rgb '#1f77b4' notitle, '' using 'heading_deg':'postural' with points pt 5 ps 1.0 lc rgb '#1f77b4' title 'postural balance only'"
if (has_stepping && has_postural) { eval('plot '.stepping_area.', '.postural_area) } \
else { if (has_stepping) { eval('plot '.stepping_area) } else { eval('plot '.postural_area) } }
