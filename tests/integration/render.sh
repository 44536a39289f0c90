#!/usr/bin/env bash
# The offline renderer, `timpanistd render` (server/doc/architecture.md): options, exit codes,
# error messages, the trajectory and motion files of the kinematic plan, and
# byte-identical output. In: small scores written here and the shipped
# gesture database. Out: one "ok NAME" / "not ok NAME" line per check.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/render
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

cat >"$work/two-hands.score" <<'EOF'
# both hands, a ramp, a rest, a fraction
tempo 100
R legato one_third
L legato one_third
ramp 140 4
R accent centre ff
L staccato rim p 0.5
rest
R tenuto one_third
L vertical_accent one_third f
EOF
printf 'tempo 90\nR legato one_third\nR legato sideways\n' >"$work/bad.score"

run() { # exit status of the daemon; stderr in $work/stderr
    "$daemon" "$@" 2>"$work/stderr" >"$work/stdout"
}

# --- usage ---------------------------------------------------------------
run render --help
check "render --help exits 0 and prints the usage" \
    test $? -eq 0 -a -n "$(grep -- '--kinematic' "$work/stdout")"
check "render --help says the trajectory's tips are the felt balls' centres and their radius" \
    bash -c "grep -q 'centres of the felt' '$work/stdout' && grep -q 'radius 0.017 m' '$work/stdout'"
check "render --help names --motion-rate" grep -q -- '--motion-rate HZ' "$work/stdout"
run render
check "render without a score is bad usage (exit 2)" test $? -eq 2
run render "$work/two-hands.score" --kinematic --bogus x
check "an unknown option is bad usage (exit 2)" test $? -eq 2
run render "$work/two-hands.score" --kinematic --sound piano --trajectory "$work/t.csv"
check "an unknown --sound is bad usage (exit 2)" test $? -eq 2
run render "$work/two-hands.score" --kinematic --gains elbow:1:2 --trajectory "$work/t.csv"
check "--gains with an unknown joint is bad usage (exit 2)" test $? -eq 2
run render "$work/two-hands.score" --kinematic --seed -3
check "a negative --seed is bad usage (exit 2)" test $? -eq 2

# --- bad input -----------------------------------------------------------
run render "$work/bad.score" --kinematic --trajectory "$work/bad.csv"
status=$?
check "a malformed score exits 2" test $status -eq 2
check "a malformed score is reported as FILE:LINE:COL: error:" \
    grep -qE "^$work/bad.score:3:[0-9]+: error: " "$work/stderr"
check "a malformed score writes no file" test ! -e "$work/bad.csv"
run render "$work/missing.score" --kinematic --trajectory "$work/t.csv"
check "a missing score exits 2 with a message" test $? -eq 2 -a -s "$work/stderr"
run render "$work/two-hands.score" --kinematic --data "$work/nowhere" --trajectory "$work/t.csv"
check "a missing gesture database exits 1 with a message" test $? -eq 1 -a -s "$work/stderr"

# --- every output checked before any work ----------------------------------
# refused NAME TEXT ARGS...: the render of two-hands.score with ARGS exits 2,
# writes nothing and says TEXT, naming no temporary file.
refused() {
    local name=$1 text=$2
    shift 2
    run render "$work/two-hands.score" "$@"
    local status=$?
    check "$name: exit 2" test $status -eq 2
    check "$name: the message says '$text'" grep -qF -- "$text" "$work/stderr"
    check "$name: no temporary file named or left" \
        bash -c "! grep -q partial '$work/stderr' && test -z \"\$(find '$work' -name '*.partial*')\""
}
refused "--audio y.mp3" "cannot write $work/y.mp3 (--audio): expected a .wav or .flac" \
    --audio "$work/y.mp3" --events "$work/ok.csv"
check "--audio y.mp3 writes no other output" test ! -e "$work/ok.csv"
refused "an output in a missing directory" "cannot write $work/nowhere/e.csv (--events): no such directory" \
    --events "$work/nowhere/e.csv"
refused "two outputs on one file" "cannot write $work/./same.csv (--trajectory): the same file as --events" \
    --events "$work/same.csv" --trajectory "$work/./same.csv"
refused "an output that is a directory" "cannot write $work (--motion): it is a directory" \
    --motion "$work"
refused "an output over the score" "it is the score being rendered" \
    --kinematic --trajectory "$work/two-hands.score"
check "the score refused as an output is left as it was" grep -q '^tempo 100' "$work/two-hands.score"
run render "$work/two-hands.score" --audio "$work/upper.WAV"
check "--audio takes .WAV in capitals" test $? -eq 0 -a -s "$work/upper.WAV"

# A bad output is found before the simulation: on a long score it fails in a
# small fraction of the time the render takes.
awk 'BEGIN { print "tempo 120"; for (i = 0; i < 48; i++) print (i % 2 ? "L" : "R"), "legato one_third" }' \
    >"$work/long.score"
ms() { local t0; t0=$(date +%s%N); "$@" 2>/dev/null >/dev/null; echo $((($(date +%s%N) - t0) / 1000000)); }
render_ms=$(ms "$daemon" render "$work/long.score" --events "$work/long.csv")
refuse_ms=$(ms "$daemon" render "$work/long.score" --events "$work/long2.csv" --audio "$work/long.mp3")
echo "# render of 48 notes ${render_ms} ms, refusal of a bad --audio ${refuse_ms} ms"
check "a bad output is refused in under a tenth of the render's time" \
    test $((refuse_ms * 10)) -lt "$render_ms"
check "the refused render wrote nothing" test ! -e "$work/long2.csv"

# --- the kinematic plan ----------------------------------------------------
run render "$work/two-hands.score" --kinematic --events "$work/e.csv"
status=$?
check "--kinematic refuses --events (the plan has no contacts, exit 2)" \
    test $status -eq 2 -a ! -e "$work/e.csv"
check "the refusal of --events says why" grep -q "contacts" "$work/stderr"

traj=$work/plan.csv
run render "$work/two-hands.score" --kinematic --trajectory "$traj" --motion "$work/plan.bvh"
check "render --kinematic --trajectory --motion exits 0" test $? -eq 0
check "the trajectory has the contract's header" \
    test "$(head -n 1 "$traj")" = "time,left_x,left_y,left_z,right_x,right_y,right_z"
check "no temporary file is left behind" \
    test -z "$(find "$work" -name '*.partial')"
check "every trajectory row has 7 numbers at 200 Hz from time 0" awk -F, '
    NR == 1 { next }
    NF != 7 { exit 1 }
    { for (i = 1; i <= 7; i++) if ($i !~ /^-?[0-9]+\.[0-9]+$/) exit 1 }
    NR == 2 && $1 != 0 { exit 1 }
    NR > 2 && ($1 - previous < 0.00499 || $1 - previous > 0.00501) { exit 1 }
    { previous = $1; rows++ }
    END { exit rows < 200 }' "$traj"
# the last note is at 1 + 0.6 + 0.6 + 3 * 0.6 * 100 / 140 ... within 5 s
check "the trajectory covers the score" awk -F, 'END { exit !($1 > 4.5) }' "$traj"
check "both sticks reach the head and rise above it" awk -F, '
    NR > 1 { lmin = (NR == 2 || $4 < lmin) ? $4 : lmin; lmax = ($4 > lmax) ? $4 : lmax
             rmin = (NR == 2 || $7 < rmin) ? $7 : rmin; rmax = ($7 > rmax) ? $7 : rmax }
    END { exit !(lmin < 0.02 && rmin < 0.02 && lmax > 0.1 && rmax > 0.1) }' "$traj"
check "the right stick plays on the right of the head, the left on the left" awk -F, '
    NR > 1 && ($7 < 0.03) && !($6 > 0 || $5 < 0.05) { bad = 1 }
    NR > 1 && ($4 < 0.03) && !($3 < 0 || $2 < 0.05) { bad = 1 }
    END { exit bad }' "$traj"

bvh=$work/plan.bvh
check "the motion is a BVH file with a hierarchy and motion" \
    bash -c "head -n 1 '$bvh' | grep -q '^HIERARCHY' && grep -q '^MOTION' '$bvh'"
frames=$(awk '/^Frames:/ { print $2 }' "$bvh" 2>/dev/null)
rows=$(awk '/^Frame Time:/ { on = 1; next } on { n++ } END { print n + 0 }' "$bvh" 2>/dev/null)
check "the BVH has as many rows as it declares frames" test -n "$frames" -a "$frames" = "$rows"
check "the BVH holds both arms" \
    bash -c "grep -q 'JOINT RightShoulder' '$bvh' && grep -q 'JOINT LeftShoulder' '$bvh'"

run render "$work/two-hands.score" --kinematic --trajectory "$work/again.csv" \
    --motion "$work/again.bvh"
check "two renders of the same score are byte-identical" \
    bash -c "cmp -s '$traj' '$work/again.csv' && cmp -s '$bvh' '$work/again.bvh'"

# --- the physics -------------------------------------------------------------
events=$work/sim-events.csv
run render "$work/two-hands.score" --events "$events" --trajectory "$work/sim.csv" \
    --motion "$work/sim.bvh" --audio "$work/sim.wav"
check "render with the physics exits 0" test $? -eq 0
check "the events have the contract's columns" \
    test "$(head -n 1 "$events")" = "time,hand,note,primary,x,y,r,theta,velocity,force,contact_ms,impulse,drum,pitch_hz,stroke"
check "without a drums line every contact is on drum 1 at 150 Hz, each note one stroke (0)" awk -F, '
    NR > 1 && ($13 != 1 || $14 != 150 || $15 != 0) { bad = 1 }
    END { exit bad || NR < 2 }' "$events"
printf '%s\n' 'drums 29:F2 26:A2 23:D3' 'R legato one_third mf 1 A2' 'L legato one_third mf 1 A2' \
    'tune 2 Bb2' 'rest 2' 'R legato one_third mf 1 Bb2' >"$work/set.score"
run render "$work/set.score" --events "$work/set-events.csv"
check "on a set of three, each note's contacts are on its drum (2) at its tuning, the tune line's from then on" \
    test "$(awk -F, 'NR > 1 && $4 == 1 { printf "%s:%s:%s ", $13, $14, $15 }' "$work/set-events.csv")" = \
    "2:110.000:0 2:110.000:0 2:116.541:0 "
check "every note has exactly one primary contact" awk -F, '
    NR > 1 && $4 == 1 && $3 >= 0 { seen[$3]++ }
    END { for (n = 0; n < 6; n++) if (seen[n] != 1) exit 1 }' "$events"
check "the contacts are in time order with positive speed, force and duration" awk -F, '
    NR > 1 && ($1 < previous || $9 <= 0 || $10 <= 0 || $11 <= 0) { bad = 1 }
    NR > 1 { previous = $1 }
    END { exit bad }' "$events"
check "each primary contact is by the scored hand" awk -F, '
    NR > 1 && $4 == 1 && $3 >= 0 { hand[$3] = $2 }
    END { exit !(hand[0] == "right" && hand[1] == "left" && hand[2] == "right" &&
                 hand[3] == "left" && hand[4] == "right" && hand[5] == "left") }' "$events"
check "the simulated trajectory is at 200 Hz" awk -F, '
    NR > 2 && ($1 - previous < 0.00499 || $1 - previous > 0.00501) { exit 1 }
    NR > 1 { previous = $1 }' "$work/sim.csv"
check "the simulated motion has as many frames as its Frames line says, at 500 Hz" awk '
    /^Frames:/ { frames = $2; next } /^Frame Time:/ { time = $3; body = 1; next }
    body { rows++; if (NF != width && width) bad = 1; width = NF }
    END { exit !(frames > 100 && rows == frames && time == 0.002 && !bad) }' "$work/sim.bvh"
# every 5th and every 2nd step of 1 ms: the last samples within 5 steps
check "the simulated trajectory and motion cover the same steps" bash -c "
    rows=\$(( \$(wc -l <'$work/sim.csv') - 1 )); frames=\$(awk '/^Frames:/ { print \$2 }' '$work/sim.bvh')
    gap=\$(( (frames - 1) * 2 - (rows - 1) * 5 )); test \$gap -ge 0 -a \$gap -lt 5"
# the motion's frame rate: a whole divisor of the physics' step rate
frame_time() { awk '/^Frame Time:/ { print $3 }' "$1"; }
run render "$work/two-hands.score" --motion "$work/rate-1500.bvh" --rate 1500
check "at --rate 1500 the motion keeps 500 Hz (every 3rd step)" \
    test $? -eq 0 -a "$(frame_time "$work/rate-1500.bvh")" = 0.00200000
run render "$work/two-hands.score" --motion "$work/rate-1234.bvh" --rate 1234
check "at --rate 1234 the motion is at 1234/2 Hz, a whole divisor" \
    test $? -eq 0 -a "$(frame_time "$work/rate-1234.bvh")" = 0.00162075
run render "$work/two-hands.score" --motion "$work/at-250.bvh" --motion-rate 250
check "--motion-rate 250 writes frames 4 ms apart" \
    test $? -eq 0 -a "$(frame_time "$work/at-250.bvh")" = 0.00400000
run render "$work/two-hands.score" --motion "$work/at-300.bvh" --motion-rate 300
check "--motion-rate that does not divide the step rate is bad usage (exit 2) and says so" \
    bash -c "test $? -eq 2 -a ! -e '$work/at-300.bvh' && grep -q 'whole multiple' '$work/stderr'"
run render "$work/two-hands.score" --kinematic --motion "$work/plan-120.bvh" --motion-rate 120
check "the plan alone is sampled at any --motion-rate" \
    test $? -eq 0 -a "$(frame_time "$work/plan-120.bvh")" = 0.00833333
check "the audio is a 48 kHz WAV file" \
    bash -c "head -c 4 '$work/sim.wav' | grep -q RIFF && test \$(stat -c %s '$work/sim.wav') -gt 48000"
run render "$work/two-hands.score" --events "$work/sim-again.csv" --trajectory "$work/sim-again-t.csv" \
    --motion "$work/sim-again.bvh" --audio "$work/sim-again.wav"
check "two physics renders are byte-identical" bash -c "cmp -s '$events' '$work/sim-again.csv' &&
    cmp -s '$work/sim.csv' '$work/sim-again-t.csv' && cmp -s '$work/sim.bvh' '$work/sim-again.bvh' &&
    cmp -s '$work/sim.wav' '$work/sim-again.wav'"
run render "$work/two-hands.score" --events "$work/soft.csv" --gains wrist_flex:1:0
check "--gains changes the simulated strokes" \
    bash -c "test $? -eq 0 && ! cmp -s '$events' '$work/soft.csv'"
# Contacts and notes (server/doc/architecture.md: primary 1 for the first contact of a note).
# The undamped elbow of Figure 6's bad gains throws strays: contacts long
# after a stroke's impact, which still belong to that hand's latest note.
primaries_sound() { # EVENTS NOTES: every primary has a note, once each, in order
    awk -F, -v notes="$2" '
        NR == 1 { last = -1; next }
        $3 < 0 { bad = 1 }
        $4 == 1 { if ($3 < 0 || $3 <= last) bad = 1; last = $3; seen[$3]++ }
        END { for (n = 0; n < notes; n++) if (seen[n] != 1) bad = 1; exit bad }' "$1"
}
check "physics render: primaries have notes, one per note, in note order" \
    primaries_sound "$events" 6
run render data/scores/fig6-legato.score --events "$work/bad-gains.csv" --gains elbow_flex:45:0
check "bad gains: the render exits 0 with rebounds and strays among its contacts" \
    test $? -eq 0 -a "$(awk -F, 'NR > 1 && $4 == 0' "$work/bad-gains.csv" | wc -l)" -gt 4
check "bad gains: every contact has a note; primaries one per note, in note order" \
    primaries_sound "$work/bad-gains.csv" 4
run render "$work/two-hands.score" --events "$work/wild.csv" --gains shoulder_y:5:0 \
    --gains elbow_flex:5:0
status=$?
check "when the watchdog resets the body the render fails (exit 1) and says why" \
    test $status -eq 1 -a -n "$(grep -i 'reset' "$work/stderr")"
check "a failed render leaves no file behind" test ! -e "$work/wild.csv"

# --- humanized timing ----------------------------------------------------------
# --humanize MS moves each onset by a normal draw of that spread, seeded by
# --seed: the same seed gives the same file, another seed another; the
# primaries' offsets from the scored onsets spread about MS.
cat >"$work/sixteen.score" <<'EOF2'
tempo 120
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
R legato one_third
L legato one_third
EOF2
run render "$work/sixteen.score" --events "$work/exact.csv"
run render "$work/sixteen.score" --events "$work/human-1.csv" --humanize 8 --seed 1
status=$?
run render "$work/sixteen.score" --events "$work/human-1-again.csv" --humanize 8 --seed 1
run render "$work/sixteen.score" --events "$work/human-2.csv" --humanize 8 --seed 2
check "--humanize renders, the same seed gives the same file, another seed another" \
    bash -c "test $status -eq 0 && cmp -s '$work/human-1.csv' '$work/human-1-again.csv' &&
             ! cmp -s '$work/human-1.csv' '$work/human-2.csv'"
# the primary onsets' offsets from the exact render: a spread of 8 ms give or
# take what 16 draws allow (3 to 14 ms), every note still struck once
check "--humanize 8 spreads the primaries' onsets by about 8 ms, each note struck once" \
    awk -F, 'FNR == 1 { file++; next } $4 == 1 && $3 >= 0 { t[file, $3] = $1 }
        END { for (n = 0; n < 16; n++) { if (!((1, n) in t) || !((2, n) in t)) exit 1
                                         d = t[2, n] - t[1, n]; sum += d * d }
              sd = sqrt(sum / 16) * 1000; print "# spread " sd " ms"; exit !(sd > 3 && sd < 14) }' \
    "$work/exact.csv" "$work/human-1.csv"
run render "$work/sixteen.score" --kinematic --humanize 21
check "a --humanize over 20 ms is bad usage (exit 2)" test $? -eq 2

# ---- what did not play as scored is said -------------------------------------
# A mf roll of 16 strokes with the automatic gains plays cleanly; an undamped
# fulcrum (--gains grip_y:3:0) lets each stick bounce back onto the head; one
# far too weak to hold the stick (grip_y:0.2:0.002) leaves strokes unstruck.
# render writes its files and warns of the last two.
printf 'tempo 60\nrate 8\nR roll one_third mf 2\n' >"$work/roll.score"
for case in "clean" "bouncing grip_y:3:0" "limp grip_y:0.2:0.002"; do
    read -r name gains <<<"$case"
    run render "$work/roll.score" --events "$work/roll-$name.csv" ${gains:+--gains "$gains"}
    echo "$?" >"$work/roll-$name.status"
    cp "$work/stderr" "$work/roll-$name.err"
done
said() { sed -n "s/.*note 0: \([0-9]*\) of its 16 strokes $1.*/\1/p" "$2"; }
check "a roll whose strokes buzz is rendered (exit 0), with a warning at its line and column" \
    bash -c "test \"\$(cat '$work/roll-bouncing.status')\" = 0 &&
             grep -q '^timpanistd render: warning: line 3, column 1: note 0: [0-9]* of its 16 strokes met the head again within 30 ms of their impact (a buzz)\(; its strokes struck [0-9]* % softer on average than single strokes of their dynamic (struck harder, they buzzed, missed or went uneven)\)\?\$' '$work/roll-bouncing.err'"
check "the warning counts the strokes the events show meeting the head again within 30 ms" \
    awk -F, -v said="$(said "met the head again" "$work/roll-bouncing.err")" '
        NR == 1 { next } $4 == 1 { last[$2] = $1; next }
        $2 in last && $1 - last[$2] < 0.030 && !seen[$2, last[$2]]++ { n++ }
        END { print "# " n " buzzed, " said " said"; exit !(n == said && n > 0) }' \
    "$work/roll-bouncing.csv"
check "a roll with strokes never struck is rendered, the warning counting the events' primaries" \
    awk -F, -v said="$(said "never struck" "$work/roll-limp.err")" '
        NR == 1 { next } $4 == 1 && $3 == 0 { n++ }
        END { print "# " 16 - n " unstruck, " said " said"; exit !(said > 0 && 16 - n == said) }' \
    "$work/roll-limp.csv"
check "a roll played cleanly is rendered without a word" test ! -s "$work/roll-clean.err"

# A roll's strokes are matched to single strokes' force; a loud German roll
# at 9 strokes/s struck that hard buzzes, so it is played softer, and said.
printf 'performer boris\ndrums 26:A2\ntempo 60\nrate 9\nR roll one_third ff 4\n' >"$work/loud.score"
printf 'performer boris\ndrums 26:A2\ntempo 60\nR legato one_third ff 2\n' >"$work/single.score"
run render "$work/loud.score" --events "$work/loud.csv"
loud_status=$?
cp "$work/stderr" "$work/loud.err"
run render "$work/single.score" --events "$work/single.csv"
softer=$(sed -n 's/^timpanistd render: warning: line 5, column 1: note 0: its strokes struck \([0-9]*\) % softer on average than single strokes of their dynamic (struck harder, they buzzed, missed or went uneven)$/\1/p' "$work/loud.err")
check "a roll too loud for its rate is rendered (exit 0), said to be softer at its line" \
    test "$loud_status" = 0 -a -n "$softer"
check "the roll is as much softer as the events show against a single ff stroke (±1 %)" \
    awk -F, -v said="$softer" -v single="$(awk -F, '$4 == 1 { print $10; exit }' "$work/single.csv")" '
        NR == 1 { next } $4 == 1 { n++; sum += $10 }
        END { short = 100 * (1 - sum / n / single); print "# " short " % softer, " said " said"
              exit !(n > 30 && short - said <= 1 && said - short <= 1) }' "$work/loud.csv"
check "the roll so played does not buzz" \
    awk -F, 'NR == 1 { next } $4 == 1 { last[$2] = $1; next }
        $2 in last && $1 - last[$2] < 0.030 { n++ } END { exit n > 0 }' "$work/loud.csv"

exit $((failures > 0))
