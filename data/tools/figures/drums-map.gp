# drums-map.gp — where the sticks struck each drum of a set, like the paper's
# Figure 9(c) for every head: one panel per drum, in the order the player sees
# them from left to right, each head a circle of its own radius with the beat
# locations' rings (r/a = 0.667 and 0.9) dashed and the primary impacts on it
# as open marks sized and coloured by their peak force (one colour scale for
# every drum); the right hand's as circles, the left hand's as triangles. A
# panel's title names the drum, its size and the pitches it sounded.
#
# In (gnuplot -e): events (CSV of `timpanistd render` with the drum and
# pitch_hz columns), sizes (the sizes in inches by place, space-separated, as
# the score's `drums` line), order (the places from the player's left to
# right, space-separated), pitches (by place, the first and last pitch_hz of
# its primary impacts, 0 0 for a drum not struck), title, out (PNG).
# Out: the PNG.
n = words(sizes)
set terminal pngcairo size (430 * n), 560 font "sans,11"
set output out
set datafile separator ","
set datafile columnheaders
stats events using (column("primary") == 1 ? column("force") : NaN) name "F" nooutput
radius_of(place) = 0.33 * word(sizes, place) / 26.0
on_drum(place, hand, value) = (column("drum") == place && strcol("hand") eq hand && \
                               column("primary") == 1) ? value : NaN
mark_size(force) = 0.8 + 3.2 * sqrt(force / F_max)
set palette defined (0 "#2c7bb6", 1 "#ffffbf", 2 "#d7191c")
set cbrange [0:F_max]
set size ratio -1
set grid
largest = 0
do for [place = 1:n] { largest = radius_of(place) > largest ? radius_of(place) : largest }
limit = 1.1 * largest
set multiplot layout 1, n title title font "sans,13"
do for [slot = 1:n] {
    place = int(word(order, slot))
    a = radius_of(place)
    p_low = real(word(pitches, 2 * place - 1))
    p_high = real(word(pitches, 2 * place))
    set xrange [-limit:limit]
    set yrange [-limit:limit]
    set xlabel "y (m, to the player's right)"
    set ylabel (slot == 1 ? "x (m, towards the player)" : "")
    set title sprintf("drum %d: %s-inch, %s", place, word(sizes, place), \
                      p_low <= 0 ? "not struck" : (p_low == p_high ? sprintf("%.1f Hz", p_low) : \
                      sprintf("%.1f then %.1f Hz", p_low, p_high)))
    set object 1 circle at 0,0 size a fillstyle empty border lc rgb "black" lw 2 behind
    set object 2 circle at 0,0 size 0.667 * a fillstyle empty border lc rgb "gray50" dt 2 behind
    set object 3 circle at 0,0 size 0.9 * a fillstyle empty border lc rgb "gray50" dt 2 behind
    if (slot == n) { set colorbox; set cblabel "peak force (N)" } else { unset colorbox }
    set key bottom left
    plot events using (on_drum(place, "right", column("y"))):(column("x")): \
                      (mark_size(column("force"))):(column("force")) \
             with points pt 6 ps variable lw 1.5 lc palette title (slot == 1 ? "right hand" : ""), \
         events using (on_drum(place, "left", column("y"))):(column("x")): \
                      (mark_size(column("force"))):(column("force")) \
             with points pt 8 ps variable lw 1.5 lc palette title (slot == 1 ? "left hand" : "")
}
unset multiplot
