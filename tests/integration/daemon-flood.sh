#!/usr/bin/env bash
# timpanistd serve under a flood: 20 000 random and malformed datagrams
# (tests/integration/client/tp-osc-flood.c, a fixed seed) with valid
# commands among them, at about 10 000 a second. Afterwards the daemon
# answers /ping, its resident memory has grown by less than a bound, its
# step loop skipped no steps and dropped no events, and it still plays a
# /hit. Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-flood
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; }
trap cleanup EXIT

. tests/integration/lib.bash

FLOOD=$TEST_BIN/tp-osc-flood
require_program "$FLOOD"
CLIENT=$TEST_BIN/tp-osc-client
require_program "$CLIENT"

: >"$OUT/serve.log"
timeout -s KILL 120 "$DAEMON" serve --port 0 --data data 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

# timeout(1) runs the daemon as its child.
SERVE_PID=$(pgrep -P "$DPID" | head -n 1)
check "the daemon runs under timeout(1) as its child" test -n "$SERVE_PID"
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$SERVE_PID/status"; }
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }

# A first, small flood brings the allocators of the daemon's threads to
# their working size; memory is measured from there.
timeout -s KILL 20 "$FLOOD" "$PORT" 2000 1 10000 5 >"$OUT/warm-up.txt"
rss_before=$(rss_kb)
timeout -s KILL 45 "$FLOOD" "$PORT" 20000 7 10000 50 >"$OUT/flood.txt"
flood_status=$?
rss_after=$(rss_kb)
F=$OUT/flood.txt
growth=$((rss_after - rss_before))
echo "# flood: $(value sent "$F") datagrams sent, $(value errors_received "$F") /error replies;" \
    "/ping after it p50 $(value ping_p50_ms "$F") ms, max $(value ping_max_ms "$F") ms;" \
    "loop worst lateness $(value late_worst_ms "$F") ms, p99 $(value late_p99_ms "$F") ms," \
    "$(value steps_late "$F") steps late of $(value steps "$F")," \
    "$(value steps_skipped "$F") skipped ($(value steps_skipped_busy "$F") by the loop's own work);" \
    "$(value commands_refused "$F") commands refused as busy;" \
    "resident memory $rss_before -> $rss_after kB ($growth kB)"

check "the daemon survives 20 000 random and malformed datagrams" kill -0 "$DPID"
check "at least 20 000 datagrams were sent" test "$(value sent "$F")" -ge 20000
check "the malformed ones were answered with /error" test "$(value errors_received "$F")" -ge 5000
check "after the flood every one of 50 /ping gets its /pong" test "$(value ping_answered "$F")" = 50
# The issue's bound is 50 ms; timings are not pass/fail on a shared machine,
# so the test allows ten times that (bench-osc.sh reports the figure).
check "the slowest /pong after the flood comes within 500 ms (10x the 50 ms bound)" \
    awk -v v="$(value ping_max_ms "$F")" 'BEGIN { exit !(v != "" && v >= 0 && v < 500) }'
check "the step loop answers /status after the flood" test "$flood_status" -eq 0
# A stall over 100 ms skips steps. It is the loop's own when the step before
# it used 50 ms of CPU (steps_skipped_busy); the machine being shared, the
# scheduler's own stalls are reported, not failed.
# Not under a sanitizer (TP_SANITIZER), whose slower code makes it a timing question.
[ -n "${TP_SANITIZER:-}" ] ||
    check "the step loop skipped no steps through work of its own (all skipped: $(value steps_skipped "$F"))" \
        test "$(value steps_skipped_busy "$F")" = 0
check "no event was dropped" test "$(value events_dropped "$F")" = 0
# 4 MB: a score, its plan and two bodies (the most a flood may leave loaded)
# take well under 1 MB; a leak of 200 bytes a datagram would show as 4 MB.
# Not under a sanitizer (TP_SANITIZER): ASan's quarantine keeps freed memory resident.
[ -n "${TP_SANITIZER:-}" ] || check "resident memory grew by less than 4 MB ($growth kB)" test "$growth" -lt 4096

unreadable_lines=$(grep -ac 'OSC error' "$OUT/serve.log")
check "unreadable datagrams take a log line a second, not one each ($unreadable_lines lines)" \
    test "$unreadable_lines" -le 10
# A right-hand /hit, with the live defaults back and no score playing (the
# flood may have left one looping, whose strokes would take the hit's
# place); the flood's last hits may still land first. Bodies the flood asked
# for with /grip are built first (seconds each under a sanitizer): the
# /status, which keeps its place behind them, says when they are done.
out=$(timeout -s KILL 90 "$CLIENT" "$PORT" <<'EOF' | tee "$OUT/hit.txt"
send /subscribe i $PORT
send /score/loop i 0
send /score/stop
send /gains/auto
send /grip s german
send /variation s legato
send /dynamic s mf
send /tempo f 90
send /status
expect /status 60000
wait 1500
send /hit s R
expect /hit/planned 5000
wait 1500
send /unsubscribe i $PORT
EOF
)
check "after the flood a /hit still brings its /impact" \
    grep -qE '^recv /impact right .* -1 1 150$' <<<"$(sed -n '/^recv \/hit\/planned right/,$p' <<<"$out")"

kill -TERM "$DPID"
wait "$DPID"
status=$?
DPID=""
check "SIGTERM after the flood stops the daemon with exit status 0" test "$status" -eq 0

[ "$failures" -eq 0 ]
