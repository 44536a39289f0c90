#!/usr/bin/env bash
# Benchmarks of timpanistd serve over loopback OSC (figures, never pass/fail):
# /ping -> /pong round trip p50/p99; /hit -> /impact latency per variation;
# timetagged hits: impact onset and /impact arrival against the timetag;
# the step loop's lateness at 1 kHz, idle and while 10 000 OSC messages a
# second arrive; CPU of an idle daemon; resident memory; the loop's
# lateness while scores are loaded and played and the grip changes; /ping
# while /grip builds bodies; 20 000 random and malformed datagrams
# (tests/integration/client/tp-osc-flood.c): /ping after them against the
# issue's 50 ms bound, memory and the loop's lateness.
set -u
cd "$(dirname "$0")/../.."
DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/bench-osc
BENCH=build/bin/bench-osc
FLOOD=build/bin/tp-osc-flood
mkdir -p "$OUT"
pid=""
trap '[ -n "$pid" ] && kill -TERM "$pid" 2>/dev/null' EXIT

start() {
    : >"$OUT/serve.log"
    "$DAEMON" serve --data data --port 0 --rate 1000 2>"$OUT/serve.log" &
    pid=$!
    PORT=""
    for _ in $(seq 100); do
        PORT=$(sed -n 's/.*listening on [0-9.]*:\([0-9]*\).*/\1/p' "$OUT/serve.log")
        [ -n "$PORT" ] && return 0
        sleep 0.05
    done
    echo "the daemon did not start" >&2
    exit 1
}
stop() { kill -TERM "$pid"; wait "$pid" 2>/dev/null; pid=""; }
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

# CPU over an idle stretch, as a percentage of one core.
cpu_percent() {
    local seconds=$1 before after hz
    hz=$(getconf CLK_TCK)
    before=$(cpu_ticks "$pid")
    sleep "$seconds"
    after=$(cpu_ticks "$pid")
    awk -v t=$((after - before)) -v s="$seconds" -v hz="$hz" 'BEGIN { printf "%.1f", 100 * t / hz / s }'
}

start
sleep 1
echo "idle daemon at 1 kHz: CPU $(cpu_percent 5) % of one core"
echo "resident memory: $(awk '/VmRSS/ {print $2, $3}' /proc/$pid/status) (peak $(awk '/VmHWM/ {print $2, $3}' /proc/$pid/status))"
"$BENCH" "$PORT" status steps steps_late late_p99_ms late_worst_ms | sed 's/^/idle loop: /'
"$BENCH" "$PORT" ping 2000
"$BENCH" "$PORT" hits 3
"$BENCH" "$PORT" ready "${READY_HITS:-50}" "$OUT/ready-tips.csv"
"$BENCH" "$PORT" status "latency_ms_*" "preparation_ms_*" | sed 's/^/status: /'
"$BENCH" "$PORT" timetag 10
"$BENCH" "$PORT" status timetag_hits timetag_error_ms timetag_worst_ms | sed 's/^/impact onset - timetag: /'
stop

start
sleep 1
before=$(cpu_ticks "$pid")
"$BENCH" "$PORT" flood 10000 5
after=$(cpu_ticks "$pid")
echo "daemon CPU during the flood: $(awk -v t=$((after - before)) -v hz="$(getconf CLK_TCK)" 'BEGIN { printf "%.1f", 100 * t / hz / 5 }') % of one core"
"$BENCH" "$PORT" status steps steps_late steps_skipped steps_skipped_busy late_p99_ms late_worst_ms commands_refused events_dropped | sed 's/^/loop under flood: /'
echo "resident memory after the flood: $(awk '/VmRSS/ {print $2, $3}' /proc/$pid/status)"
stop

# Scores loaded and played, and grips changed, again and again: the loop's
# worst lateness shows whether that work stalls it.
start
sleep 1
"$BENCH" "$PORT" scores 4 256
"$BENCH" "$PORT" status steps steps_late steps_skipped steps_skipped_busy late_p99_ms late_worst_ms | sed 's/^/loop while scores and grips change: /'
stop

# /ping while /grip changes build bodies (on the preparation thread, so the
# OSC thread keeps answering; before it, pings waited up to 0.4 s).
start
sleep 1
"$BENCH" "$PORT" grip-ping 8
"$BENCH" "$PORT" status steps_skipped steps_skipped_busy late_worst_ms | sed 's/^/loop while grips change: /'
stop

# 20 000 random and malformed datagrams at 10 000 a second, then 200 pings.
start
sleep 1
rss_before=$(awk '/VmRSS/ {print $2}' /proc/$pid/status)
"$FLOOD" "$PORT" 20000 7 10000 200 >"$OUT/flood.txt"
rss_after=$(awk '/VmRSS/ {print $2}' /proc/$pid/status)
awk '$1 == "sent" || $1 == "errors_received" { printf "%s %s, ", $1, $2 }
     $1 ~ /^ping_/ { printf "%s %s, ", $1, $2 } END { print "" }' "$OUT/flood.txt" |
    sed 's/, $//; s/^/after 20 000 malformed datagrams: /'
max_ms=$(awk '$1 == "ping_max_ms" {print $2}' "$OUT/flood.txt")
echo "slowest /pong after the flood: $max_ms ms, the issue's bound 50 ms:" \
    "$(awk -v v="$max_ms" 'BEGIN { print (v != "" && v < 50) ? "within" : "BEYOND" }')"
awk '$1 ~ /^(steps|steps_late|steps_skipped|steps_skipped_busy|late_worst_ms|late_p99_ms|commands_refused|events_dropped)$/ { printf "%s %s ", $1, $2 } END { print "" }' \
    "$OUT/flood.txt" | sed 's/^/loop during the flood: /'
echo "resident memory: $rss_before -> $rss_after kB ($((rss_after - rss_before)) kB)"
stop
