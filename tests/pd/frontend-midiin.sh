#!/usr/bin/env bash
# frontend-midiin.sh — live MIDI in (patches/tp-midiin.pd) without a MIDI
# device or a daemon: tests/pd/frontend/midiin-test.pd sends notein- and
# ctlin-shaped messages to its inlet and prints the OSC messages it puts
# out for tp-client: velocities either side of each dynamic band, channel
# filtering, a held note (/hit, then /roll 1, then /roll 0 on release) and a
# note with the sustain pedal down (a roll at once, ended by the pedal).
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-midiin
mkdir -p "$out"
timeout 10 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open tests/pd/frontend/midiin-test.pd >"$out/pd.log" 2>&1
status=$?
sent=$(sed -n 's/^to-daemon: //p' "$out/pd.log")
line() { printf '%s\n' "$sent" | sed -n "$1"; }

failed=0
check "a short note-on is one /hit at once with the note's name (60: C4) and its velocity's dynamic (100: f)" \
    test "$(line 1p)" = "/hit R legato one_third f C4"
check "velocities 40 41 56 57 71 72 87 88 103 104 127 give pp p p mp mp mf mf f f ff ff (timpanistd import's bands)" \
    test "$(line '2,12p' | cut -d' ' -f5 | tr '\n' ' ')" = "pp p p mp mp mf mf f f ff ff "
check "the hands alternate from note to note" \
    test "$(line '1,6p' | cut -d' ' -f2 | tr '\n' ' ')" = "R L R L R L "
check "with the channel box at 2 a note on channel 1 is ignored and one on channel 2 (65: F4) played" \
    test "$(line 13p | cut -d' ' -f6)" = "F4"
check "a note held past the hold time is /hit, then /roll 1 with its dynamic and pitch, then /roll 0 at its note-off (channel 0: omni)" \
    test "$(line '14,16p' | tr '\n' ';')" = "/hit L legato one_third mf D3;/roll 1 one_third mf D3;/roll 0;"
check "with the sustain pedal down a note rolls at once and the roll ends when the pedal is released" \
    test "$(line '17,18p' | tr '\n' ';')" = "/roll 1 one_third f C3;/roll 0;"
check "and nothing else is sent" test "$(printf '%s\n' "$sent" | wc -l)" = 18
loads_cleanly() { [ "$status" -eq 0 ] && ! frontend_problems "$out/pd.log"; }
check "the abstraction loads and quits with no error" loads_cleanly
exit "$failed"
