# fig6.gp — the paper's Figure 6: four legato strokes of one hand, played
# with the automatic servo gains (left column) and with deliberately bad gains
# (right column). Top: the right tip's height; bottom: the peak force of each
# stroke's primary impact, so that the artifact (one stroke far louder than
# the others) stands out.
#
# In (gnuplot -e): auto_traj, auto_events, bad_traj, bad_events (CSV files of
#                  `timpanistd render`), bad_label (what the bad gains were),
#                  out (PNG).
# Out: the PNG.
set terminal pngcairo size 1200,800 font "sans,11"
set output out
set datafile separator ","
set datafile columnheaders
set grid
right_colour = "#1f5fa8"
bad_colour = "#c0392b"
primary_force(hand) = (strcol("hand") eq hand && column("primary") == 1) ? column("force") : NaN

# the largest force of both runs sets one scale for the two force panels
stats auto_events using (primary_force("right")) name "A" nooutput
stats bad_events using (primary_force("right")) name "B" nooutput
force_top = 1.15 * (A_max > B_max ? A_max : B_max)
# and the highest tip of both runs one scale for the two height panels
stats auto_traj using "right_z" name "HA" nooutput
stats bad_traj using "right_z" name "HB" nooutput
height_top = 1.1 * (HA_max > HB_max ? HA_max : HB_max)

set multiplot layout 2,2 title "Four legato strokes (Figure 6): automatic gains against bad gains" font "sans,13"
set xlabel "time (s)"
set ylabel "right tip height above the head (m)"
set yrange [0:height_top]
set title "automatic gains"
plot auto_traj using "time":"right_z" with lines lw 1.5 lc rgb right_colour notitle
set title "bad gains: ".bad_label
plot bad_traj using "time":"right_z" with lines lw 1.5 lc rgb bad_colour notitle

set xlabel "stroke"
set ylabel "peak impact force (N)"
set yrange [0:force_top]
set xrange [0.4:4.6]
set xtics 1
set boxwidth 0.6
set style fill solid 0.8
set title "automatic gains"
plot auto_events using (column("note") + 1):(primary_force("right")) with boxes lc rgb right_colour notitle, \
     "" using (column("note") + 1):(primary_force("right")):(sprintf("%.0f N", primary_force("right"))) with labels offset 0,0.8 notitle
set title "bad gains: ".bad_label
plot bad_events using (column("note") + 1):(primary_force("right")) with boxes lc rgb bad_colour notitle, \
     "" using (column("note") + 1):(primary_force("right")):(sprintf("%.0f N", primary_force("right"))) with labels offset 0,0.8 notitle
unset multiplot
