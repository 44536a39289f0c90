# tip-height.gp — the stick tips' height above the head against time, from a
# trajectory CSV of `timpanistd render` (the paper's Figures 7 and 8), with
# the primary impacts of the events CSV marked on the head's plane.
#
# In (gnuplot -e): traj, events ("" for none), out (PNG), title,
#                  panels ("both": one panel with both hands; "split": the
#                  right hand above the left).
# Out: the PNG.
set terminal pngcairo size 1200,(panels eq "split" ? 800 : 480) font "sans,11"
set output out
set datafile separator ","
set datafile columnheaders
set grid
set xlabel "time (s)"
set ylabel "tip height above the head (m)"
set key top right
right_colour = "#1f5fa8"
left_colour = "#c0392b"
impact_at(hand) = (strcol("hand") eq hand && column("primary") == 1) ? 0.0 : NaN

if (panels eq "split") {
    set multiplot layout 2,1 title title font "sans,13"
    set title "right hand"
    if (strlen(events) > 0) {
        plot traj using "time":"right_z" with lines lw 1.5 lc rgb right_colour title "right tip", \
             events using "time":(impact_at("right")) with points pt 7 ps 0.8 lc rgb "black" title "impacts"
    } else {
        plot traj using "time":"right_z" with lines lw 1.5 lc rgb right_colour title "right tip"
    }
    set title "left hand"
    if (strlen(events) > 0) {
        plot traj using "time":"left_z" with lines lw 1.5 lc rgb left_colour title "left tip", \
             events using "time":(impact_at("left")) with points pt 7 ps 0.8 lc rgb "black" title "impacts"
    } else {
        plot traj using "time":"left_z" with lines lw 1.5 lc rgb left_colour title "left tip"
    }
    unset multiplot
} else {
    set title title font "sans,13"
    if (strlen(events) > 0) {
        plot traj using "time":"right_z" with lines lw 1.5 lc rgb right_colour title "right tip", \
             traj using "time":"left_z" with lines lw 1.5 lc rgb left_colour title "left tip", \
             events using "time":(column("primary") == 1 ? 0.0 : NaN) with points pt 7 ps 0.8 lc rgb "black" title "impacts"
    } else {
        plot traj using "time":"right_z" with lines lw 1.5 lc rgb right_colour title "right tip", \
             traj using "time":"left_z" with lines lw 1.5 lc rgb left_colour title "left tip"
    }
}
