#!/usr/bin/env bash
# timpanistd under faults: (a) a subscriber whose port is closed (ICMP port
# unreachable) and clients gone before their reply; (b) scores replaced
# while they play, of either grip, looping or not, by /score/text and
# /score/load; (c) absurd servo gains through /gains (refused, or reset by
# the watchdog until /gains/auto); (d) SIGTERM during a render; (e) /ping
# while bodies are built, and a /hit after a /grip. Prints "ok NAME" /
# "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-faults
mkdir -p "$OUT"
failures=0
pids=()

cleanup() {
    for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null; done
}
trap cleanup EXIT

. tests/integration/lib.bash

CLIENT=$TEST_BIN/tp-osc-client
require_program "$CLIENT"

rm -rf "$OUT/scores"
mkdir -p "$OUT/scores"
# A: the right hand alone, 24 notes at 200 bpm (7.2 s; one hand's notes
# 0.3 s apart, as close as the playable-stroke rule allows); B: the left
# hand alone, French grip, 8 notes.
{ echo "tempo 200"; echo "start 0.7"; for _ in $(seq 24); do echo "R legato one_third"; done; } \
    >"$OUT/scores/right.score"
SCORE_B='grip\sfrench\ntempo\s200\nstart\s0.7\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\nL\sstaccato\sone_third\n'

: >"$OUT/serve.log"
timeout -s KILL 90 "$DAEMON" serve --port 0 --data data --scores "$OUT/scores" 2>"$OUT/serve.log" &
DPID=$!
pids+=("$DPID")
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1
SERVE_PID=$(pgrep -P "$DPID" | head -n 1)

client() { timeout -s KILL 60 "$CLIENT" "$PORT"; }
status_value() { sed -n "s/^recv \/status .* $1 \([-+0-9.e]*\) .*/\1/p" <<<"$2" | tail -n 1; }
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$SERVE_PID/status"; }

# ---- (a) a closed subscriber port ------------------------------------------
# A client that has exited leaves its port closed: sends to it bring ICMP
# port unreachable.
DEAD_PORT=$(echo "echo bye" | client | sed -n 's/^client-port //p')
for _ in 1 2 3; do printf 'send /status\nsend /pose\n' | client >/dev/null; done
out=$(client <<EOF
send /subscribe i $DEAD_PORT
send /subscribe i \$PORT
send /score/text s tempo\s240\nstart\s0.7\nR\slegato\sone_third\nL\slegato\sone_third\nR\slegato\sone_third\nL\slegato\sone_third\nR\slegato\sone_third\nL\slegato\sone_third\n
expect /score/loaded 2000
send /tips i 1
send /score/play
wait 2300
send /tips i 0
send /status
expect /status 2000
send /unsubscribe i $DEAD_PORT
send /unsubscribe i \$PORT
send /ping
expect /pong 1000
EOF
)
notes=$(grep -E '^recv /impact ' <<<"$out" | awk '{print $10}' | grep -E '^[0-9]+$' | sort -u | wc -l)
echo "# a closed subscriber port: $notes of 6 notes arrived at the other subscriber;" \
    "sends_failed $(status_value sends_failed "$out"), loop worst lateness" \
    "$(status_value late_worst_ms "$out") ms, $(status_value steps_late "$out") steps late"
check "with a closed subscriber port the other subscriber gets every note's /impact ($notes of 6)" \
    test "$notes" -eq 6
check "and /tip at 100 Hz meanwhile" test "$(grep -c '^recv /tip right' <<<"$out")" -ge 200
# Steps skipped after a step that used 50 ms of CPU are the loop's own
# (steps_skipped_busy); others are the shared machine's scheduler's.
check "the loop skipped no steps through work of its own and dropped no event" \
    test "$(status_value steps_skipped_busy "$out")" = 0 -a "$(status_value events_dropped "$out")" = 0
check "replies to clients gone, and a closed subscriber, leave the daemon answering" \
    grep -qx 'recv /pong' <<<"$out"

# ---- (b) scores replaced while they play -----------------------------------
# Each swap is followed by a marker "swapped-to-HAND" 60 ms after its
# /score/play: the new score is the HAND's, the old one the other hand's.
# A score of the other grip waits for its body (seconds on a loaded machine:
# its /score/loaded is awaited up to 8 s). Under a sanitizer (TP_SANITIZER)
# bodies take about three times longer to build: listen longer.
slow=1
[ -z "${TP_SANITIZER:-}" ] || slow=3
swap() { printf 'send %s\nexpect /score/loaded 8000\nsend /score/play\nwait 60\necho swapped-to-%s\nwait %s\n' "$1" "$2" "$(($3 * slow))"; }
rss_before=$(rss_kb)
script="send /subscribe i \$PORT
send /score/loop i 1
$(swap "/score/load s right.score" right 1300)
$(swap "/score/text s ${SCORE_B/french/german}" left 1200)
send /score/loop i 0
$(swap "/score/load s right.score" right 1200)
$(swap "/score/text s $SCORE_B" left 1200)
send /score/stop
send /grip s german
wait 400
# (two bodies are built before this one plays: listen for its first stroke)
send /score/play
wait 60
echo swapped-to-left
expect /impact $((8000 * slow))
wait 500
send /score/stop
send /score/loop i 0
wait 600
send /hit s L
wait 800
send /status
expect /status 2000
send /unsubscribe i \$PORT"$'\n'
out=$(client <<<"$script")
rss_after=$(rss_kb)
printf '%s\n' "$out" >"$OUT/swaps.txt"
# Per swap: was the new score heard, and how many strokes of the old one
# (scored notes, note >= 0, of the other hand) landed after the marker.
read -r swaps heard stray < <(awk '
    function close_swap() { if (side != "") { swaps++; heard += got } }
    /^swapped-to-/ { close_swap(); side = substr($1, 12); got = 0 }
    /^recv \/impact / && $NF >= 0 && side != "" { if ($3 == side) got = 1; else stray++ }
    END { close_swap(); print swaps + 0, heard + 0, stray + 0 }' <<<"$out")
echo "# $swaps score swaps (the same grip, to French and back, looping or not, by" \
    "/score/text, /score/load and a replay after a /grip, then a /hit): the new score heard after $heard, $stray strokes of the old" \
    "score after a swap; loop worst lateness $(status_value late_worst_ms "$out") ms," \
    "$(status_value steps_skipped "$out") steps skipped;" \
    "resident memory $rss_before -> $rss_after kB"
check "after each of $swaps score swaps while playing the new score plays ($heard)" \
    test "$swaps" -eq 5 -a "$heard" -eq 5
check "no stroke of the old score lands more than 60 ms after a swap ($stray)" test "$stray" -eq 0
# Not under a sanitizer (TP_SANITIZER): its 3-5x slower code makes a swap's
# step a timing question, which make test does not decide on.
[ -n "${TP_SANITIZER:-}" ] ||
    check "swapping scores and grips never stalls the step loop (no step skipped by its own work)" \
        test "$(status_value steps_skipped_busy "$out")" = 0
check "nor holds it inside a body or score preparation" \
    test "$(grep -ac 'held the step loop' "$OUT/serve.log")" -eq 0
# Not under a sanitizer (TP_SANITIZER): ASan's quarantine keeps freed memory resident.
[ -n "${TP_SANITIZER:-}" ] || check "the swaps leave resident memory within 2 MB ($((rss_after - rss_before)) kB)" \
    test $((rss_after - rss_before)) -lt 2048

# ---- (c) absurd gains --------------------------------------------------------
refusals=(
    "/gains sff elbow_flex nan 1|wrong arguments"
    "/gains sff elbow_flex 1 inf|wrong arguments"
    "/gains sff elbow_flex -inf 1|wrong arguments"
    "/gains sff elbow_flex -5 1|out of range"
    "/gains sff elbow_flex 1 -0.5|out of range"
    "/gains sff elbow_flex 1e7 1|out of range"
    "/gains sff elbow_flex 1 2e6|out of range"
)
check_errors "${refusals[@]}"

out=$(client <<'EOF'
send /subscribe i $PORT
send /gains sff elbow_flex 1e6 1e6
send /gains sff shoulder_y 1e6 0
send /gains sff wrist_flex 1e6 1e6
wait 200
send /hit s R
expect /error 10000
send /status
expect /status 1000
echo auto
send /gains/auto
wait 300
send /status
expect /status 1000
send /hit ss R accent
expect /impact 3000
wait 300
send /status
expect /status 1000
send /unsubscribe i $PORT
EOF
)
printf '%s\n' "$out" >"$OUT/gains.txt"
resets=$(grep '^recv /status' <<<"$out" | sed -n 's/.* watchdog_resets \([0-9]*\) .*/\1/p')
absurd=$(sed -n 1p <<<"$resets")
after_auto=$(sed -n 2p <<<"$resets")
last=$(sed -n 3p <<<"$resets")
force=$(sed -n '/^auto$/,$p' <<<"$out" | sed -n 's/^recv \/impact right [^ ]* [^ ]* [^ ]* [^ ]* [^ ]* \([0-9.e+-]*\) .*/\1/p' | head -n 1)
logged=$(grep -ac 'watchdog: ' "$OUT/serve.log")
echo "# gains of 1e6 accepted: $absurd watchdog resets, $logged log lines;" \
    "after /gains/auto: resets $after_auto -> $last, an accent's force ${force:-none} N"
check "gains of 1e6 (the limit) are accepted and the watchdog resets the body" \
    test "${absurd:-0}" -gt 0
check "the watchdog's resets are logged at most once a second ($logged lines)" test "$logged" -le 3
check "/status counts them, and after /gains/auto they stop" test "${after_auto:-x}" = "${last:-y}"
check "after /gains/auto a /hit plays with a sane force (${force:-none} N)" \
    awk -v f="$force" 'BEGIN { exit !(f != "" && f > 10 && f < 300) }'

# ---- (e) the OSC thread while bodies are built ------------------------------
# Three /grip changes build three bodies on the preparation thread; a /ping
# sent after them is answered at once, the /status sent after it only once
# they are done (it keeps its place behind them). Timings are not pass/fail
# here: the ratio of the two, measured in one run, is.
out=$(client <<'EOF'
send /grip s french
send /grip s german
send /grip s french
at 0 /ping
send /status
expect /status 20000
send /subscribe i $PORT
send /tips i 1
wait 300
echo french
send /hit s R
expect /impact 3000
wait 1000
send /grip s german
send /hit s R
echo german
expect /impact 10000
wait 300
send /tips i 0
send /unsubscribe i $PORT
EOF
)
pong_ms=$(sed -n 's/^recv \/pong dt_ms=\([0-9.]*\)$/\1/p' <<<"$out")
status_ms=$(sed -n 's/^recv \/status .* dt_ms=\([0-9.]*\)$/\1/p' <<<"$out")
# The right tip's highest point in each stroke, m.
top() { sed -n "/^$1\$/,/^recv \/impact/p" <<<"$out" | awk '$2 == "/tip" && $3 == "right" && $6 > z { z = $6 } END { print z + 0 }'; }
french_m=$(top french)
german_m=$(top german)
echo "# while three bodies are built: /pong after ${pong_ms:-none} ms, /status after" \
    "${status_ms:-none} ms; the right tip's top in a /hit after /grip french $french_m m," \
    "right after /grip german $german_m m"
check "a /ping is answered while bodies are built, in under a tenth of the time they take" \
    awk -v p="$pong_ms" -v s="$status_ms" 'BEGIN { exit !(p != "" && s != "" && p < s / 10) }'
check "a command after a /grip keeps its place behind it (/status comes after the bodies)" \
    awk -v p="$pong_ms" -v s="$status_ms" 'BEGIN { exit !(s != "" && s > p) }'
# The French grip lifts the stick about 2.6 times as high as the German
# (README: 396 / 153 mm of vertical range).
check "a /hit sent right after a /grip plays with the new grip's body (tip top French > 1.5 German)" \
    awk -v f="$french_m" -v g="$german_m" 'BEGIN { exit !(g > 0 && f > 1.5 * g) }'

kill -TERM "$DPID"
wait "$DPID"
check "the daemon stops with exit status 0 after the faults" test $? -eq 0

# ---- (d) SIGTERM during a render ----------------------------------------------
R=$OUT/render
rm -rf "$R"
mkdir -p "$R"
render() {
    timeout -s KILL 60 "$DAEMON" render data/scores/bench-240.score --data data \
        --events "$R/e.csv" --trajectory "$R/t.csv" --audio "$R/a.wav" --motion "$R/m.bvh" 2>>"$R/log" &
    RPID=$!
    pids+=("$RPID")
}
# The timeout(1) process's child is the renderer.
render_child() { pgrep -P "$RPID" | head -n 1; }
echo "an earlier render" >"$R/e.csv"
before=$(md5sum <"$R/e.csv")

render
sleep 0.3
kill -TERM "$(render_child)"
wait "$RPID"
early=$?
left_early=$(cd "$R" && ls | grep -v '^log$' | tr '\n' ' ')

render
for _ in $(seq 1000); do
    ls "$R" | grep -q partial && break
    sleep 0.005
done
seen=$(ls "$R" | grep partial | tr '\n' ' ')
kill -TERM "$(render_child)"
wait "$RPID"
late=$?
left_late=$(cd "$R" && ls | grep -v '^log$' | tr '\n' ' ')
echo "# SIGTERM during a render: early exit status $early (left: $left_early);" \
    "while writing ($seen) exit status $late (left: $left_late)"
check "SIGTERM while a render simulates ends it by the signal (status 143)" test "$early" -eq 143
check "SIGTERM while it writes its files (${seen:-none seen}) ends it by the signal too" \
    test "$late" -eq 143 -a -n "$seen"
check "no output and no temporary file is left by either" \
    test "$left_early" = "e.csv " -a "$left_late" = "e.csv "
check "an existing output file is left as it was" test "$(md5sum <"$R/e.csv")" = "$before"

render
wait "$RPID"
check "an uninterrupted render writes all four files and no temporary one" \
    test $? -eq 0 -a "$(cd "$R" && ls | grep -v '^log$' | tr '\n' ' ')" = "a.wav e.csv m.bvh t.csv "

[ "$failures" -eq 0 ]
