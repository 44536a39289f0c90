#!/usr/bin/env bash
# timpanistd serve and live hits from a client that means harm, with an
# independent client (python-osc): hits an hour ahead and far-future
# bundles in ascending and descending order up to the limit, and a /hit
# flood, while the step loop keeps its rate and its memory; timetags too far
# ahead or behind; a /grip behind far-future hits; a timetagged hit across
# a 2 s SIGSTOP; queued hits cancelled by /hit/clear and /score/stop; a
# watchdog reset reported to a subscriber. Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-live
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; [ -n "${SERVE_PID:-}" ] && kill -CONT "$SERVE_PID" 2>/dev/null; }
trap cleanup EXIT

. tests/integration/lib.bash

use_python_osc
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }

start_daemon() {
    : >"$1"
    timeout -s KILL 150 "$DAEMON" serve --port 0 --data data 2>"$1" &
    DPID=$!
    PORT=$(listening_port "$1" "$DPID")
    SERVE_PID=$(pgrep -P "$DPID" | head -n 1)
}
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$SERVE_PID/status"; }

start_daemon "$OUT/serve.log"
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

# ---- the flood -------------------------------------------------------------
# Three rounds at /tempo 240 (a hand's strokes need about 0.28 s between them):
# 300 bundles 3..60 s ahead, hands alternating, in ascending timetags, then
# 300 in descending ones (each round answered 256 times /hit/planned and then
# refused, and cleared), then 20 000 /hit as fast as the socket takes them
# (most refused: a hand's strokes too close together).
# The loop's rate is the ratio of steps run to steps due over the flood.
# The flood runs twice: the first brings the queues' pages and the
# allocators of the daemon's threads to their working size, memory is
# measured over the second.
flood() {
    "$PYTHON" - "$PORT" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
client.send("/subscribe", client.port)  # all its replies wanted (osc_budget.h)
before = client.status()
def round_of(timetags):
    planned = refused = errors = 0
    for i, tag in enumerate(timetags):
        client.send_content(tposc.bundle(tag, tposc.message("/hit", "R" if i % 2 else "L")))
        if i % 32 == 31:
            time.sleep(0.002)
    for _, address, args in client.collect(1.5):
        planned += address == "/hit/planned"
        refused += address == "/error" and "256 live strokes" in str(args)
        errors += address == "/error"
    client.send("/hit/clear")
    cleared = client.expect("/hit/cleared", 3.0)
    client.collect(0.5)
    return planned, refused, cleared[0] if cleared else -1, errors
client.send("/tempo", 240.0)
now = time.time()
up = round_of([now + 3 + 57 * i / 300 for i in range(300)])
now = time.time()
down = round_of([now + 59.9 - 57 * i / 300 for i in range(300)])
client.send("/tempo", 90.0)
hit = tposc.message("/hit", "R").dgram
start = time.monotonic()
for i in range(20000):
    client.send_dgram(hit)
flood_s = time.monotonic() - start
got = client.collect(1.0)
client.send("/hit/clear")
cleared = client.expect("/hit/cleared", 3.0)
client.collect(1.0)
after = client.status()
due = after["steps_due"] - before["steps_due"]
run = after["steps"] - before["steps"]
for name, figures in (("ascending", up), ("descending", down)):
    print(name + "_planned", figures[0]); print(name + "_refused", figures[1])
    print(name + "_cleared", figures[2]); print(name + "_errors", figures[3])
print("flood_rate_per_s %.0f" % (20000 / flood_s))
print("flood_planned", sum(1 for _, a, _ in got if a == "/hit/planned"))
print("flood_cleared", cleared[0] if cleared else -1)
print("steps_run", run)
print("steps_due", due)
print("rate_ratio %.4f" % (run / due))
for key in ("steps_skipped", "steps_late_busy", "steps_skipped_busy", "late_worst_ms", "hits_pending", "commands_refused"):
    print(key, after[key])
client.send("/unsubscribe", client.port)
EOF
}
flood >"$OUT/warm-up.txt"
rss_before=$(rss_kb)
flood >"$OUT/flood.txt"
rss_after=$(rss_kb)
F=$OUT/flood.txt
echo "# live flood: ascending bundles $(value ascending_planned "$F") planned, $(value ascending_refused "$F") refused," \
    "descending $(value descending_planned "$F") planned, $(value descending_refused "$F") refused;" \
    "/hit flood at $(value flood_rate_per_s "$F")/s, $(value flood_planned "$F") planned;" \
    "steps run / due $(value steps_run "$F") / $(value steps_due "$F") = $(value rate_ratio "$F")," \
    "$(value steps_late_busy "$F") late through the loop's own work, worst lateness $(value late_worst_ms "$F") ms;" \
    "resident memory $rss_before -> $rss_after kB"
for order in ascending descending; do
    # the rest refused as beyond the 256, or as busy when the command queue
    # was full (the loop applies 4 /hit a step)
    check "far-future bundles in $order order: 256 planned, the other 44 refused" \
        test "$(value ${order}_planned "$F")" = 256 -a "$(value ${order}_refused "$F")" -gt 0 \
        -a "$(value ${order}_errors "$F")" = 44
    check "and /hit/clear cancels all 256 ($order)" test "$(value ${order}_cleared "$F")" = 256
done
check "a /hit flood plans at most 256 strokes ($(value flood_planned "$F"))" \
    test "$(value flood_planned "$F")" -le 256
check "after /hit/clear no hit is pending" test "$(value hits_pending "$F")" = 0
# Ratios of one run are pass/fail; lateness in ms is not (a shared machine).
[ -n "${TP_SANITIZER:-}" ] ||
    check "the step loop keeps its rate through the flood (steps run / due $(value rate_ratio "$F") >= 0.98)" \
        awk -v r="$(value rate_ratio "$F")" 'BEGIN { exit !(r >= 0.98) }'
[ -n "${TP_SANITIZER:-}" ] ||
    check "no step was made late by the loop's own work ($(value steps_late_busy "$F"))" \
        test "$(value steps_late_busy "$F")" -le 5
[ -n "${TP_SANITIZER:-}" ] ||
    check "resident memory returns after the flood (within 2 MB: $((rss_after - rss_before)) kB)" \
        test $((rss_after - rss_before)) -lt 2048

# ---- timetags out of bounds, a /grip behind far hits, /score/stop -----------
"$PYTHON" - "$PORT" >"$OUT/bounds.txt" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
def reply(dgram):
    client.send_dgram(dgram)
    for _ in range(5):
        item = client.receive(2.0)
        if item and item[0] in ("/hit/planned", "/error"):
            return item
    return None
hit = tposc.message("/hit", "R")
print("far", reply(tposc.raw_bundle(0xFFFFFFFF, 0, hit)))
print("old", reply(tposc.bundle(time.time() - 10 * 365 * 86400, hit)))
print("late", reply(tposc.bundle(time.time() - 0.2, hit)))
client.collect(1.5)
# a hit 20 s ahead, then /grip french: the grip waits for it, and a /hit
# after the /grip waits for the grip
print("ahead", reply(tposc.bundle(time.time() + 20, hit)))
client.send("/grip", "french")
time.sleep(1.0)
s = client.status()
print("waiting", s["grip"], s["grip_next"], s["hits_pending"], s["hits_held"])
client.send("/hit", "L")
time.sleep(0.2)
s = client.status()
print("held", s["grip"], s["grip_next"], s["hits_pending"], s["hits_held"])
client.send("/hit/clear")
print("cleared", client.expect("/hit/cleared", 2.0))
time.sleep(0.3)
s = client.status()
print("swapped", s["grip"], s["grip_next"], s["hits_pending"], s["hits_held"])
client.send("/grip", "german")
time.sleep(1.0)
# a hit 10 s ahead cancelled by /score/stop, with an /error saying so
print("ahead", reply(tposc.bundle(time.time() + 10, hit)))
client.send("/score/stop")
print("stopped", client.expect("/error", 2.0))
EOF
B=$OUT/bounds.txt
check "a timetag of 0xFFFFFFFF seconds is refused as too far ahead" grep -q "^far ('/error', \['/hit: timetag .* ahead: at most 60 s ahead'\])" "$B"
check "a bundle ten years old is refused as too far in the past" grep -q "^old ('/error', \['/hit: timetag .* in the past: at most 1 s late'\])" "$B"
check "a bundle 200 ms late plays at once and says how late" \
    awk '/^late/ { v = $0; sub(/.*, /, "", v); sub(/\].*/, "", v); exit !(v + 0 >= 195) }' "$B"
check "a /grip behind a hit 20 s ahead waits, and /status says so (grip german, grip_next french)" \
    grep -q "^waiting german french 1 0$" "$B"
check "a /hit sent after it waits for the grip" grep -q "^held german french 1 1$" "$B"
check "/hit/clear cancels both" grep -q "^cleared \[2\]$" "$B"
check "and the grip then changes at once" grep -q "^swapped french none 0 0$" "$B"
check "/score/stop cancels a queued hit with an /error" grep -qE "^stopped ..?/hit: 1 of your hits still to come cancelled by /score/stop" "$B"

# ---- replies that tell the truth (issue 12.3) ----------------------------------
# 20 /hit right legato one_third mf a second for 3 s: each /hit/planned is
# followed by its /impact, on its spot; the others are refused saying when
# the hand is free. Two timetagged hits 0.1 s apart: the second refused. A
# hit on a hand a playing score is about to use: refused.
"$PYTHON" - "$PORT" >"$OUT/truth.txt" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
client.send("/subscribe", client.port)
time.sleep(0.2)
start = time.monotonic()
for i in range(60):
    client.send("/hit", "right", "legato", "one_third", "mf")
    time.sleep(max(0.0, start + (i + 1) / 20 - time.monotonic()))
got = client.collect(2.0)
planned = [m for m in got if m[1] == "/hit/planned"]
refused = [m for m in got if m[1] == "/error"]
impacts = [m for m in got if m[1] == "/impact"]
print("planned", len(planned))
print("refused", len(refused))
print("refused_saying_when", sum(1 for m in refused if "the hand is free from" in m[2][0]))
print("impacts", len(impacts))
print("worst_r_error %.3f" % max(abs(m[2][3] - 0.667) for m in impacts) if impacts else "worst_r_error none")
tag = time.time() + 3.0
client.send_content(tposc.bundle(tag, tposc.message("/hit", "L")))
client.send_content(tposc.bundle(tag + 0.1, tposc.message("/hit", "L")))
replies = [m for m in client.collect(1.0) if m[1] in ("/hit/planned", "/error")]
print("pair", [m[1] for m in replies])
print("pair_error", replies[1][2][0] if len(replies) > 1 else "")
client.collect(3.0)
client.send("/score/text", "start 1.0\ntempo 60\nR legato one_third\nR legato one_third\n")
client.expect("/score/loaded", 3.0)
client.send("/score/play")
time.sleep(0.2)
client.send_content(tposc.bundle(time.time() + 1.0, tposc.message("/hit", "R")))
print("over_score", client.expect("/error", 2.0))
client.send("/score/stop")
client.send("/unsubscribe", client.port)
EOF
T=$OUT/truth.txt
echo "# 20 /hit a second for 3 s: $(value planned "$T") planned, $(value impacts "$T") impacts" \
    "(worst r off 0.667 by $(value worst_r_error "$T")), $(value refused "$T") refused"
check "every /hit/planned of a 20-a-second stream is followed by its /impact ($(value planned "$T") planned, $(value impacts "$T") impacts)" \
    test "$(value planned "$T")" -gt 0 -a "$(value planned "$T")" = "$(value impacts "$T")"
check "on its spot (r within 0.05 of 0.667: worst $(value worst_r_error "$T"))" \
    awk -v v="$(value worst_r_error "$T")" 'BEGIN { exit !(v != "none" && v < 0.05) }'
check "the others are refused, each saying when the hand is free" \
    test "$(value refused "$T")" -gt 0 -a "$(value refused "$T")" = "$(value refused_saying_when "$T")" \
    -a $(($(value planned "$T") + $(value refused "$T"))) -eq 60
check "of two timetagged hits 0.1 s apart for one hand the second is refused" \
    grep -q "^pair \['/hit/planned', '/error'\]$" "$T"
check "a hit too close to a playing score's stroke on that hand is refused" \
    grep -q "^over_score .*right hand's stroke at" "$T"

# ---- a stall: SIGSTOP for 2 s with a timetagged hit planned ------------------
"$PYTHON" - "$PORT" "$SERVE_PID" >"$OUT/stall.txt" <<'EOF'
import os, signal, sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
pid = int(sys.argv[2])
client.send("/subscribe", client.port)
tag = time.time() + 1.5
client.send_content(tposc.bundle(tag, tposc.message("/hit", "R")))
print("planned", client.expect("/hit/planned", 2.0))
time.sleep(0.3)
os.kill(pid, signal.SIGSTOP)
time.sleep(2.0)
os.kill(pid, signal.SIGCONT)
got = client.collect(3.5)
for arrival, address, args in got:
    if address in ("/impact", "/error"):
        print(address, args)
s = client.status()
print("timetag_error_ms", s["timetag_error_ms"])
print("steps_skipped", s["steps_skipped"])
client.send("/unsubscribe", client.port)
EOF
S=$OUT/stall.txt
echo "# a timetagged hit across a 2 s SIGSTOP: $(grep -E '^/error|^timetag_error_ms' "$S" | tr '\n' ' ')"
check "after a 2 s stall the hit's sender is told its impact landed late, with the true figure" \
    grep -qE "^/error ..?/hit: the right hand's impact landed (19[5-9][0-9]|20[0-9][0-9])\.[0-9] ms after its timetag" "$S"
check "and /status's timetag_error_ms is that wall-clock figure (about 2000 ms)" \
    awk '$1 == "timetag_error_ms" { exit !($2 > 1900 && $2 < 2300) }' "$S"

# ---- a watchdog reset reaches the subscriber -----------------------------------
"$PYTHON" - "$PORT" >"$OUT/watchdog.txt" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
listener = tposc.Client(int(sys.argv[1]))
listener.send("/subscribe", listener.port)
time.sleep(0.2)
client.send("/gains", "elbow_flex", 1e6, 1e6)
client.send("/gains", "shoulder_y", 1e6, 0.0)
client.send("/hit", "R")
time.sleep(1.5)
client.send("/gains/auto")
got = listener.collect(1.5)
print("subscriber", sum(1 for _, a, args in got if a == "/error" and "watchdog" in str(args)))
print("sender", sum(1 for _, a, args in client.collect(0.5) if a == "/error" and "watchdog" in str(args)))
print("resets", client.status()["watchdog_resets"])
listener.send("/unsubscribe", listener.port)
EOF
W=$OUT/watchdog.txt
check "a watchdog reset sends an /error to the subscriber ($(value subscriber "$W"))" test "$(value subscriber "$W")" -ge 1
check "and to the sender of the command behind it ($(value sender "$W"))" test "$(value sender "$W")" -ge 1

stop_daemon
DPID=""
check "SIGTERM stops the daemon with exit status 0 after all this" test "$stop_status" -eq 0

# ---- a timetag before the daemon started -------------------------------------
start_daemon "$OUT/serve-start.log"
out=$("$PYTHON" - "$PORT" "$(date +%s.%N)" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
started = float(sys.argv[2])
client.send_content(tposc.bundle(time.time() - 0.9, tposc.message("/hit", "R")))
print(client.expect("/hit/planned", 2.0) or client.expect("/error", 0.1))
EOF
)
check "a timetag from before the daemon started says how late it is ($out)" \
    awk -v s="$out" 'BEGIN { n = split(s, a, ", "); v = a[3]; sub(/\].*/, "", v); exit !(v + 0 >= 800) }'
stop_daemon
DPID=""

[ "$failures" -eq 0 ]
