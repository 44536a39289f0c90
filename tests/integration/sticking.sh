#!/usr/bin/env bash
# HAND auto and both, played: `auto` at a fast tempo alternates the hands
# and every note is struck; `auto` on the standard four never crosses the
# arms and puts every note on its drum; `both` strikes with both hands at once, the two
# primary impacts within 2 ms of each other for every performer and grip
# (the spreads are printed). A double stop on two drums side by side (F2+C3)
# strikes each with one hand, at once and at a single stroke's force; one on
# drums further apart is refused.
# The chooser's rules are tested
# without physics in tests/unit/test_sticking.cpp.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/sticking
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

# primaries CSV: "note hand time" of each primary impact
primaries() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
             $col["primary"] == 1 { print $col["note"], $col["hand"], $col["time"] }' "$1"
}

# ---- auto at a fast tempo: alternating hands, every note struck ---------------
{
    echo "tempo 150"
    for _ in $(seq 8); do echo "auto legato one_third f 0.5"; done
} >"$work/fast.score"
"$daemon" check -v "$work/fast.score" >"$work/fast.check"
check "check -v fast auto notes" test $? -eq 0
check "check -v shows each chosen hand, alternating" bash -c \
    "grep -E '^ +[0-9]+ ' '$work/fast.check' | awk '{ print \$3, \$12 }' | tr '\n' ' ' | grep -qx 'right auto left auto right auto left auto right auto left auto right auto left auto '"
"$daemon" render "$work/fast.score" --events "$work/fast.csv"
check "render fast auto notes" test $? -eq 0
primaries "$work/fast.csv" >"$work/fast.primaries"
check "every note struck, once" bash -c "awk '{ print \$1 }' '$work/fast.primaries' | tr '\n' ' ' | grep -qx '0 1 2 3 4 5 6 7 '"
check "the hands alternate" bash -c "awk '{ print \$2 }' '$work/fast.primaries' | tr '\n' ' ' | grep -qx 'right left right left right left right left '"

# ---- auto on the standard four: the arms never cross, every note on its drum ----
{
    printf 'drums 32:D2 29:F2 26:A2 23:D3\ntempo 100\n'
    for pitch in D2 A2 F2 A2 D2 D3 A2 D3 F2 A2 D2 F2 A2 D3 A2 F2 D2; do
        echo "auto legato one_third mf $pitch"
    done
} >"$work/four-auto.score"
"$daemon" check -v "$work/four-auto.score" >"$work/four-auto.check" 2>&1
check "check -v an auto passage on the standard four" test $? -eq 0
# the chosen hands: between two notes on different drums, the one further
# left (a lower place in the american setup) is the left hand's
check "auto on four drums: never crossing (the left hand on the drum further left)" \
    bash -c "grep -E '^ +[0-9]+ ' '$work/four-auto.check' | awk '{ d = \$9; h = \$3
        if (NR > 1 && d != pd && ((d < pd && h != \"left\") || (d > pd && h != \"right\"))) bad = 1
        pd = d } END { exit bad }'"
"$daemon" render "$work/four-auto.score" --events "$work/four-auto.csv" 2>"$work/four-auto.err"
check "render the auto passage on four drums" test $? -eq 0
check "auto on four drums: every note struck once, by its chosen hand, on its drum" bash -c \
    "diff <(grep -E '^ +[0-9]+ ' '$work/four-auto.check' | awk '{ print \$1, \$3, \$9 }') \
          <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[\$i] = i; next }
                     \$c[\"primary\"] == 1 { print \$c[\"note\"], \$c[\"hand\"], \$c[\"drum\"] }' '$work/four-auto.csv')"

# ---- both on the one drum: two primaries within 2 ms, every performer and grip --
spread_of() { # CSV: the largest spread between a note's two primaries, ms, and their count
    primaries "$1" | awk '{ n[$1]++; if (!($1 in lo) || $3 < lo[$1]) lo[$1] = $3; if (!($1 in hi) || $3 > hi[$1]) hi[$1] = $3 }
        END { worst = 0; pairs = 0; for (k in n) { if (n[k] == 2) pairs++; d = (hi[k] - lo[k]) * 1000; if (d > worst) worst = d }
              printf "%.2f %d\n", worst, pairs }'
}
for performer in $(ls data/gestures | sed -n 's/^\([a-z]*\)-\(french\|german\)-.*/\1/p' | sort -u); do
    for grip in german french; do
        name=$performer-$grip
        printf 'grip %s\nperformer %s\nboth legato one_third f\nrest\nboth legato one_third f\ntempo 60\nboth legato one_third f\n' \
            "$grip" "$performer" >"$work/$name.score"
        "$daemon" render "$work/$name.score" --events "$work/$name.csv"
        check "render $name's double stops" test $? -eq 0
        read -r spread pairs < <(spread_of "$work/$name.csv")
        echo "# both legato one_third f, $name: the two primaries within $spread ms (3 double stops)"
        check "$name: a primary for each hand of each double stop" test "$pairs" -eq 3
        check "$name: the hands within 2 ms" awk -v s="$spread" 'BEGIN { exit !(s <= 2.0) }'
    done
done
primaries "$work/anna-german.csv" | awk '{ print $1, $2 }' | tr '\n' ' ' >"$work/both.notes"
check "the events give both primaries the double stop's note number" \
    grep -qx '0 left 0 right 1 left 1 right 2 left 2 right ' "$work/both.notes"

# ---- both on two drums side by side: the issue's F2+C3, every performer and grip --
# each hand on its drum, the two within 2 ms of each other and of the onset,
# r/a within 0.05, each stroke within 12 % of the force of the same hand's
# single stroke on that drum (the torso faces between the drums, each arm
# turns about its shoulder to its own)
for performer in $(ls data/gestures | sed -n 's/^\([a-z]*\)-\(french\|german\)-.*/\1/p' | sort -u); do
    for grip in german french; do
        name=$performer-$grip-two-drums
        printf 'drums 29:F2 26:C3 23:F3\ngrip %s\nperformer %s\ntempo 60\n' "$grip" "$performer" >"$work/$name.score"
        printf 'both legato one_third f F2+C3\nL legato one_third f F2\nR legato one_third f C3\nboth legato one_third p F2+C3\nL legato one_third p F2\nR legato one_third p C3\n' \
            >>"$work/$name.score"
        "$daemon" render "$work/$name.score" --events "$work/$name.csv" 2>"$work/$name.err"
        check "render $name's double stops without a reset" \
            bash -c "[ $? -eq 0 ] && ! grep -q reset '$work/$name.err'"
        awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            $c["primary"] == 1 && !(($c["note"], $c["hand"]) in t) {
                k = $c["note"] SUBSEP $c["hand"]; t[k] = $c["time"]; d[k] = $c["drum"]; f[k] = $c["force"]
                r = $c["r"] - 0.667; if (r < 0) r = -r; if (r > mr) mr = r }
            END { bad = 0; worst = 0; fw = 0
                  for (s = 0; s <= 3; s += 3) {
                      l = s SUBSEP "left"; rr = s SUBSEP "right"
                      bad += d[l] != 1 || d[rr] != 2
                      gap = t[l] - t[rr]; if (gap < 0) gap = -gap; if (gap > worst) worst = gap
                      onset = 1 + s
                      for (h = 0; h < 2; h++) {
                          k = h ? rr : l; e = t[k] - onset; if (e < 0) e = -e; if (e > 0.002) bad++
                          a = f[(s + 1 + h) SUBSEP (h ? "right" : "left")]; x = f[k] / a - 1; if (x < 0) x = -x; if (x > fw) fw = x }
                  }
                  printf "%d %.2f %.3f %.1f\n", bad, 1000 * worst, mr, 100 * fw }' "$work/$name.csv" >"$work/$name.figures"
        read -r bad apart worst_r force <"$work/$name.figures"
        echo "# both F2+C3, $name: the two primaries $apart ms apart at most, r/a error $worst_r," \
            "forces within $force % of single strokes"
        check "$name: each hand on its drum, within 2 ms of the onset" test "$bad" -eq 0
        check "$name: the hands within 2 ms, r/a within 0.05, forces within 12 %" \
            awk -v a="$apart" -v r="$worst_r" -v f="$force" 'BEGIN { exit !(a <= 2 && r <= 0.05 && f <= 12) }'
    done
done

# ---- both on drums too far apart: refused, saying why ------------------------
printf 'drums 29:F2 26:C3 23:F3\nboth legato one_third f F2+F3\n' >"$work/far-drums.score"
"$daemon" check "$work/far-drums.score" >"$work/far-drums.check" 2>&1
status=$?
check "both F2+F3 two drums apart: check exits 2, naming the line" \
    bash -c "[ $status -eq 2 ] && grep -q '^$work/far-drums.score:2:1: error: ' '$work/far-drums.check'"
check "both F2+F3: the arms would turn too far about the shoulders" \
    grep -qE 'a double stop on drums 1 and 3 turns an arm [0-9]+ deg about its shoulder, and an arm turns at most 80 deg' "$work/far-drums.check"

exit $((failures > 0))
