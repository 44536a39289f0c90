#!/usr/bin/env bash
# frontend-score.sh — the score editor's way to the daemon: a score file read
# into [text define] (tests/pd/frontend/sample.score) leaves tp-score-text and
# tp-client as one /score/text string, one score line per text line. liblo's
# oscdump stands in for the daemon's port (tests/pd/frontend/score-text-test.pd).
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-score
mkdir -p "$out"

frontend_ports "$out" frontend-score

timeout 10 oscdump -L "$daemon_port" >"$out/sent.txt" 2>&1 &
dump_pid=$!
sleep 0.3
timeout 10 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open tests/pd/frontend/score-text-test.pd >"$out/pd.log" 2>&1
pd_status=$?
sleep 0.2
kill "$dump_pid" 2>/dev/null
wait "$dump_pid" 2>/dev/null

failed=0
sent=$out/sent.txt
# the string as oscdump prints it: /score/text s "LINE\nLINE\n...\n"
text=$(sed -n '/\/score\/text s "/,/^"$/p' "$sent")
check "the score leaves as one /score/text string" grep -q '/score/text s "' "$sent"
check "each score line is a line of the string, numbers as written" \
    bash -c 'printf "%s\n" "$1" | grep -qx "tempo 120 " &&
             printf "%s\n" "$1" | grep -qx "R legato one_third mf 0.5 " &&
             printf "%s\n" "$1" | grep -qx "L accent rim ff " &&
             printf "%s\n" "$1" | grep -qx "rest "' _ "$text"
check "a comment keeps its comma" \
    bash -c 'printf "%s\n" "$1" | grep -q "# three notes and a rest , for the front-end tests"' _ "$text"
check "the string holds the five lines and ends with a newline" \
    bash -c '[ "$(printf "%s\n" "$1" | wc -l)" -eq 6 ] && printf "%s\n" "$1" | tail -n 1 | grep -qx "\""' _ "$text"
check "the test patch opens and quits with no error" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -qE \"couldn't create|error\" '$out/pd.log'"
exit "$failed"
