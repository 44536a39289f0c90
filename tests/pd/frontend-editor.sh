#!/usr/bin/env bash
# frontend-editor.sh — the score editor's note-by-note entry: a headless Pd
# opens patches/score-editor.pd beside tests/pd/frontend/editor-driver.pd,
# which sets the entry controls and presses the editor's buttons through
# [s tp-score-editor]; liblo's oscdump stands in for the daemon and records the
# /score/text the editor sends. The text must be the lines entered, and
# `timpanistd check` must accept it with the notes and onsets they mean.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-editor
mkdir -p "$out"
rm -f "$out/sent.txt" "$out/entered.score"
timpanistd=${TIMPANISTD:-server/timpanistd}

frontend_ports "$out" frontend-editor

timeout 15 oscdump -L "$daemon_port" >"$out/sent.txt" 2>&1 &
dump_pid=$!
sleep 0.3
timeout 10 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open patches/score-editor.pd \
    -open tests/pd/frontend/editor-driver.pd >"$out/pd.log" 2>&1
pd_status=$?
sleep 0.2
kill "$dump_pid" 2>/dev/null
wait "$dump_pid" 2>/dev/null

# the string as oscdump prints it: /score/text s "LINE \nLINE \n...\n"
sed -n '/\/score\/text s "/,/^"$/p' "$out/sent.txt" |
    sed -e 's/.*\/score\/text s "//' -e '/^"$/d' -e 's/ $//' >"$out/entered.score"
printf '%s\n' "tempo 120" "L accent rim ff 0.5" "rest 1" "R legato centre p 2" >"$out/expected.score"
"$timpanistd" check "$out/entered.score" -v >"$out/check.txt" 2>&1
check_status=$?

failed=0
check "the editor sends the entered score as one /score/text" grep -q '/score/text s "' "$out/sent.txt"
check "the score text is the tempo, note, rest and note entered, in order" \
    cmp -s "$out/entered.score" "$out/expected.score"
check "add the tempo writes the tempo set in its box (120, not the default)" \
    grep -qx "tempo 120" "$out/entered.score"
check "add a rest takes the beats set in the box, not the last note's" \
    grep -qx "rest 1" "$out/entered.score"
check "remove the last line takes back the staccato note" \
    bash -c "! grep -q staccato '$out/entered.score'"
check "a word the editor does not know is refused and printed" \
    grep -qx "tp-score-editor: not understood: location bogus" "$out/pd.log"
check "timpanistd check accepts the entered score" test "$check_status" -eq 0
check "it holds 2 notes (left 1, right 1) and 1 rest" \
    bash -c "grep -qE '^ +notes +2 \(left 1, right 1\)' '$out/check.txt' &&
             grep -qE '^ +rests +1$' '$out/check.txt'"
check "the left note is at 1.00 s and the right one 0.75 s later (0.5 + 1 beats at 120 bpm)" \
    bash -c "grep -qE '^ +0 +1\.0000 +left +accent +rim +ff +0\.5 +120\.00' '$out/check.txt' &&
             grep -qE '^ +1 +1\.7500 +right +legato +centre +p +2 +120\.00' '$out/check.txt'"
problems=$(frontend_problems "$out/pd.log" | grep -cv 'not understood')
check "the editor opens, runs and quits with no error ($problems problem lines)" \
    test "$pd_status" -eq 0 -a "$problems" -eq 0
exit "$failed"
