# impact-map.gp — where the sticks struck the head, like the paper's
# Figure 9(c): the primary impacts of an events CSV on a circle of the head's
# radius, seen from above, each drawn as an open mark whose size and colour
# grow with its peak force (impacts on the same spot show as concentric
# rings); the right hand's as circles, the left hand's as triangles; the
# rings of the beat locations (r/a = 0.667 and 0.9; the centre is the
# middle) dashed.
#
# In (gnuplot -e): events (CSV of `timpanistd render`), radius (m), out (PNG).
# Out: the PNG.
set terminal pngcairo size 900,860 font "sans,11"
set output out
set datafile separator ","
set datafile columnheaders
stats events using (column("primary") == 1 ? column("force") : NaN) name "F" nooutput
set size ratio -1
limit = 1.1 * radius
set xrange [-limit:limit]
set yrange [-limit:limit]
set xlabel "y (m, towards the player's right)"
set ylabel "x (m, towards the player)"
set title "Impact positions on the head (cf. Figure 9c)" font "sans,13"
set object 1 circle at 0,0 size radius fillstyle empty border lc rgb "black" lw 2 behind
set object 2 circle at 0,0 size 0.667 * radius fillstyle empty border lc rgb "gray50" dt 2 behind
set object 3 circle at 0,0 size 0.9 * radius fillstyle empty border lc rgb "gray50" dt 2 behind
set cblabel "peak force (N)"
set palette defined (0 "#2c7bb6", 1 "#ffffbf", 2 "#d7191c")
set key top left
set grid
on_hand(hand, value) = (strcol("hand") eq hand && column("primary") == 1) ? value : NaN
mark_size(force) = 0.8 + 3.2 * sqrt(force / F_max)
plot events using (on_hand("right", column("y"))):(column("x")):(mark_size(column("force"))):(column("force")) \
         with points pt 6 ps variable lw 1.5 lc palette title "right hand", \
     events using (on_hand("left", column("y"))):(column("x")):(mark_size(column("force"))):(column("force")) \
         with points pt 8 ps variable lw 1.5 lc palette title "left hand"
