# ready-stance.gp — the stick tips' height above the head during a live
# session over OSC (bench-osc PORT session PREFIX): hits from the ready pose,
# then from the ready stance (/live/ready 1) at mf and at pp, then the stance
# off. Each /hit sent is a dotted line, each /impact a point on the head's
# plane, and the changes of stance and dynamic are labelled.
#
# In (gnuplot -e): tips (time,hand,x,y,z), marks (time,hand,what), out (PNG).
# Out: the PNG.
set terminal pngcairo size 1200,520 font "sans,11"
set output out
set datafile separator ","
set datafile columnheaders
set grid
set xlabel "time (s) in the session"
set ylabel "tip height above the head (m)"
set key top left
set yrange [-0.01:*]
set title "A live session: /hit from the ready pose, then from the ready stance (/live/ready 1) at mf and pp" font "sans,13"
right_colour = "#1f5fa8"
left_colour = "#c0392b"
mark(what) = strcol("what") eq what ? column("time") : NaN
# one hand's rows (time, hand, x, y, z) without the header
hand_rows(hand) = "< grep ',".hand.",' '".tips."'"
plot hand_rows("right") using 1:5 with lines lw 1.5 lc rgb right_colour title "right tip", \
     hand_rows("left") using 1:5 with lines lw 1.5 lc rgb left_colour title "left tip", \
     marks using (mark("hit")):(0):(0):(0.2) with vectors nohead dt 3 lc rgb "#707070" title "/hit sent", \
     marks using (mark("impact")):(0) with points pt 7 ps 0.9 lc rgb "black" title "/impact", \
     marks using (mark("ready")):(0.2):("/live/ready ".strcol("hand")) with labels left offset 0.3,0 font "sans,10" notitle, \
     marks using (mark("dynamic")):(0.2):("/dynamic ".strcol("hand")) with labels left offset 0.3,0 font "sans,10" notitle, \
     marks using (mark("ready")):(0):(0):(0.2) with vectors nohead lw 1 lc rgb "#2e8b57" notitle, \
     marks using (mark("dynamic")):(0):(0):(0.2) with vectors nohead lw 1 lc rgb "#2e8b57" notitle
