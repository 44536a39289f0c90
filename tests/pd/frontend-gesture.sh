#!/usr/bin/env bash
# frontend-gesture.sh — the gesture panel (patches/tp-gesture.pd) without a
# daemon: tests/pd/frontend/gesture-test.pd sends it sync, a stroke, then
# hand alternate and three strokes, then strokes with the drum choice (drum 3,
# the pitch F2, the previous drum), the roll toggle on and off (on the
# previous drum, then on drum 3), and prints what it puts out for tp-client.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-gesture
mkdir -p "$out"
timeout 10 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open tests/pd/frontend/gesture-test.pd >"$out/pd.log" 2>&1
status=$?
sent=$(sed -n 's/^to-daemon: //p' "$out/pd.log")

failed=0
expected_sync=$'/grip german\n/variation legato\n/location one_third\n/dynamic mf\n/tempo 90\n/live/ready 0'
check "sync puts out the five defaults of the score format and the ready toggle (off), and nothing came before" \
    test "$(printf '%s\n' "$sent" | head -n 6)" = "$expected_sync"
check "a stroke is /hit with the hand, variation, location and dynamic" \
    test "$(printf '%s\n' "$sent" | sed -n 7p)" = "/hit right legato one_third mf"
check "with hand alternate, strokes change hands each time" \
    test "$(printf '%s\n' "$sent" | sed -n '8,10p' | cut -d' ' -f2 | tr '\n' ' ')" = "left right left "
check "a stroke on drum 3 ends with @3, one on the pitch F2 with F2, one on the previous drum with neither" \
    test "$(printf '%s\n' "$sent" | sed -n '11,13p' | tr '\n' ';')" = "/hit right legato one_third mf @3;/hit right legato one_third mf F2;/hit right legato one_third mf;"
check "the roll toggle on is /roll 1 with the location and dynamic, off is /roll 0, and on drum 3 it ends with @3" \
    test "$(printf '%s\n' "$sent" | sed -n '14,17p' | tr '\n' ';')" = "/roll 1 one_third mf;/roll 0;/roll 1 one_third mf @3;/roll 0;"
loads_cleanly() { [ "$status" -eq 0 ] && ! frontend_problems "$out/pd.log"; }
check "the panel loads and quits with no error" loads_cleanly
exit "$failed"
