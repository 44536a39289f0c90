#!/usr/bin/env bash
# timpanistd serve over OSC: starts the daemon on a free port of 127.0.0.1 and
# drives it with liblo-tools' oscsend / oscdump and the scripted test client
# (tests/integration/client): ping, subscribe, hit -> impact, the timetagged
# hit's timing, scores, every /error path, path escapes, floats where ints
# are expected, the bounds, SIGTERM and SIGINT. Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon
mkdir -p "$OUT"
failures=0
pids=()

# The daemons run under timeout(1), which passes SIGTERM on to them.
cleanup() {
    for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null; done
    sleep 0.2
    for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null; done
    rm -rf "$OUT/root"
}
trap cleanup EXIT

. tests/integration/lib.bash

CLIENT=$TEST_BIN/tp-osc-client
require_program "$CLIENT"

# A scores directory with a score, a subdirectory, a symbolic link out of it
# and a secret next to it.
rm -rf "$OUT/root"
mkdir -p "$OUT/root/scores/sub"
printf 'tempo 120\nstart 0.5\nR legato one_third\nL legato one_third\n' >"$OUT/root/scores/two.score"
echo 'secret' >"$OUT/root/secret.txt"
ln -s ../secret.txt "$OUT/root/scores/escape.score"

# Starts a daemon on a free port; sets PORT and DPID.
start_daemon() {
    local log=$1
    shift
    : >"$log"
    timeout -s KILL 120 "$DAEMON" serve --port 0 --data data --scores "$OUT/root/scores" "$@" 2>"$log" &
    DPID=$!
    pids+=("$DPID")
    PORT=$(listening_port "$log" "$DPID")
}

# Runs the test client against the daemon with the script on stdin.
client() { timeout -s KILL 30 "$CLIENT" "$PORT"; }

start_daemon "$OUT/serve.log"
check "the daemon starts and reports its port" test -n "$PORT"
# The local addresses (hex, as in /proc/net/udp) bound to a UDP port.
udp_bound() { awk -v port="$(printf '%04X' "$1")" 'FNR > 1 { split($2, a, ":"); if (a[2] == port) print $2 }' /proc/net/udp /proc/net/udp6; }
check "the daemon listens on 127.0.0.1 only" test "$(udp_bound "$PORT")" = "$(printf '0100007F:%04X' "$PORT")"

out=$(client <<'EOF'
send /ping
expect /pong 2000
send /status
expect /status 2000
EOF
)
check "/ping is answered with /pong" grep -qx 'recv /pong' <<<"$out"
check "/status reports the state, the loop's lateness and the hit latencies" \
    grep -qE '^recv /status state idle .*steps_late [0-9]+ .*late_worst_ms .*preparation_ms_legato .*latency_ms_staccato' <<<"$out"

out=$(client <<'EOF'
send /score/play
expect /error 2000
EOF
)
check "/score/play with no score loaded is refused" grep -q '^recv /error /score/play: .*no score loaded' <<<"$out"

# oscsend / oscdump: an OSC client written by others subscribes a port and hits.
dump_port=$(( (PORT % 20000) + 30000 ))
while [ -n "$(udp_bound "$dump_port")" ]; do dump_port=$((dump_port + 1)); done
timeout -s KILL 15 oscdump -L "$dump_port" >"$OUT/oscdump.txt" 2>&1 &
dump_pid=$!
pids+=("$dump_pid")
sleep 0.3
oscsend 127.0.0.1 "$PORT" /subscribe i "$dump_port"
oscsend 127.0.0.1 "$PORT" /hit s R
for _ in $(seq 100); do grep -q '/contact/end' "$OUT/oscdump.txt" && break; sleep 0.05; done
check "oscsend's /hit reaches oscdump's subscription as /impact sffffffiif (note -1, drum 1 at 150 Hz)" \
    grep -qE '/impact sffffffiif "right" .* -1 1 150(\.0+)?$' "$OUT/oscdump.txt"
check "the contact's end follows as /contact/end sff" grep -qE '/contact/end sff "right"' "$OUT/oscdump.txt"
oscsend 127.0.0.1 "$PORT" /unsubscribe i "$dump_port"
kill -TERM "$dump_pid" 2>/dev/null
wait "$dump_pid" 2>/dev/null

out=$(client <<'EOF'
send /subscribe f $PORT
send /hit ss L staccato
expect /hit/planned 2000
expect /impact 5000
expect /contact/end 2000
send /unsubscribe i $PORT
send /hit s R
wait 1500
send /status
expect /status 2000
EOF
)
check "a port sent as a float subscribes" grep -q '^recv /impact left ' <<<"$out"
check "/hit is answered with /hit/planned and how long until its impact" \
    grep -qE '^recv /hit/planned left [0-9.]+ 0$' <<<"$out"
check "after /unsubscribe no /impact arrives" test "$(grep -c '^recv /impact' <<<"$out")" -eq 1
latency=$(sed -n 's/.* latency_ms_staccato \([-0-9.e]*\) .*/\1/p' <<<"$out")
check "the measured staccato hit latency is in /status ($latency ms)" \
    awk -v v="$latency" 'BEGIN { exit !(v > 0 && v < 5000) }'

out=$(client <<'EOF'
send /subscribe i $PORT
at 2500 /hit ssss R legato one_third mf
expect /hit/planned 2000
expect /impact 5000
wait 300
send /status
expect /status 2000
send /unsubscribe i $PORT
EOF
)
error_ms=$(sed -n 's/.* timetag_error_ms \([-0-9.e]*\) .*/\1/p' <<<"$out")
arrival_ms=$(sed -n 's/^recv \/impact .* dt_ms=\([-0-9.]*\)$/\1/p' <<<"$out" | head -n 1)
echo "# timetagged hit: impact onset - timetag = $error_ms ms, /impact arrival - timetag = $arrival_ms ms"
check "a timetagged hit far enough ahead is planned on time" grep -qE '^recv /hit/planned right [0-9.]+ 0 ' <<<"$out"
check "a timetagged hit's impact lands at the timetag within 2 ms" \
    awk -v v="$error_ms" 'BEGIN { exit !(v != "" && v >= -2 && v <= 2) }'
check "its /impact arrives once the peak force is known, under 25 ms after the timetag" \
    awk -v v="$arrival_ms" 'BEGIN { exit !(v != "" && v >= -2 && v <= 25) }'

out=$(client <<'EOF'
send /subscribe i $PORT
send /tempo f 60
at 2500 /hit ssss L legato rim ff
expect /impact 5000
send /tempo f 150
at 1500 /hit ssss R staccato centre pp
expect /impact 5000
wait 300
send /tempo f 90
send /status
expect /status 2000
send /unsubscribe i $PORT
EOF
)
worst_ms=$(sed -n 's/.* timetag_worst_ms \([-0-9.e]*\).*/\1/p' <<<"$out")
check "timetagged hits at 60 and 150 bpm land at their timetags within 2 ms (worst $worst_ms ms)" \
    awk -v v="$worst_ms" 'BEGIN { exit !(v != "" && v >= -2 && v <= 2) }'

# A dynamic is the score's whatever the /tempo: a mf hit strikes alike after
# /tempo 30 and /tempo 300 (the preparation shrinks, not the speed at the head).
out=$(client <<'EOF'
send /subscribe i $PORT
send /tempo f 30
send /hit ssss R legato one_third mf
expect /impact 6000
send /tempo f 300
send /hit ssss L legato one_third mf
expect /impact 6000
send /tempo f 90
send /unsubscribe i $PORT
EOF
)
speeds=$(awk '$1 == "recv" && $2 == "/impact" { printf "%s %s ", $8, $9 }' <<<"$out")
echo "# mf /hit after /tempo 30 and /tempo 300: speed and force $speeds"
check "a mf /hit strikes at the same speed and force within 10 % after /tempo 30 and /tempo 300" \
    awk -v s="$speeds" 'BEGIN { n = split(s, v, " ");
        exit !(n == 4 && v[1] > 3 && v[1] < 5 && v[3] / v[1] > 0.9 && v[3] / v[1] < 1.1 &&
               v[4] / v[2] > 0.9 && v[4] / v[2] < 1.1) }'

# (after the hand's last stroke by more than a legato mf needs at 90 bpm)
out=$(client <<'EOF'
wait 800
at -200 /hit s R
expect /hit/planned 2000
EOF
)
late=$(sed -n 's/^recv \/hit\/planned right [0-9.]* \([0-9.]*\) .*/\1/p' <<<"$out")
check "a hit timetagged in the past plays at once and says how late ($late ms)" \
    awk -v v="$late" 'BEGIN { exit !(v != "" && v >= 200) }'

out=$(client <<'EOF'
send /subscribe i $PORT
send /score/text s tempo\s120\nstart\s0.5\nR\slegato\sone_third\n
expect /score/loaded 2000
send /score/play
expect /impact 5000
expect /impact 5000
send /status
expect /status 1000
send /unsubscribe i $PORT
EOF
)
check "/score/text loads a score and replies /score/loaded with its notes" \
    grep -qE '^recv /score/loaded 1 ' <<<"$out"
check "/score/play plays it: its note 0 arrives as /impact" grep -qE '^recv /impact right .* 0 1 150( |$)' <<<"$out"

out=$(client <<'EOF'
send /subscribe i $PORT
send /score/text s tempo\s120\nstart\s0.3\nR\slegato\sone_third\n
expect /score/loaded 2000
send /score/loop i 1
send /score/play
wait 4000
send /score/loop i 0
send /score/stop
wait 1200
echo stopped
wait 1500
send /unsubscribe i $PORT
EOF
)
rounds=$(sed '/^stopped$/q' <<<"$out" | grep -cE '^recv /impact right .* 0( |$)')
check "/score/loop 1 plays the score again and again ($rounds rounds in 4 s)" test "$rounds" -ge 2
check "after /score/stop no more notes are played" \
    test "$(sed -n '/^stopped$/,$p' <<<"$out" | grep -cE '^recv /impact .* 0( |$)')" -eq 0

# Looping follows /tempo and is seamless: a one-beat score at 120 bpm looped
# with /tempo 180 strikes 500 ms after round 1, then every 333 ms (not every
# 500 ms, and with no second 0.3 s start silence between rounds).
out=$(client <<'EOF'
send /subscribe i $PORT
send /tempo f 180
send /score/text s tempo\s120\nstart\s0.3\nR\slegato\sone_third\n
expect /score/loaded 2000
at 0 /ping
send /score/loop i 1
send /score/play
wait 3300
send /score/loop i 0
send /score/stop
wait 800
send /tempo f 90
send /unsubscribe i $PORT
EOF
)
intervals=$(grep -E '^recv /impact right ' <<<"$out" | sed -n 's/.*dt_ms=\([0-9.]*\).*/\1/p' |
    awk '$1 - last > 150 { if (n++) printf "%.0f ", $1 - last; last = $1 } END { print "" }')
echo "# looping at /tempo 180, ms between rounds: $intervals"
check "a looping score's later rounds follow /tempo 180, seamlessly (500, then 333 ms apart: $intervals)" \
    awk -v list="$intervals" 'BEGIN { n = split(list, d, " "); if (n < 5 || d[1] < 485 || d[1] > 515) exit 1
        for (i = 2; i <= n; i++) if (d[i] < 318 || d[i] > 348) exit 1 }'

out=$(client <<'EOF'
send /score/load s two.score
expect /score/loaded 2000
send /score/text s tempo\s120\nR\slegato\snowhere\n
expect /error 2000
send /score/text s tempo\s60\nR\slegato\sone_third\smf\s0.15\n\sR\slegato\sone_third\smf\s0.15\n
expect /error 2000
send /status
expect /status 1000
EOF
)
check "/score/load reads a score below the scores directory" grep -qE '^recv /score/loaded 2 ' <<<"$out"
check "a score with an error is refused with its LINE:COL" grep -qE '^recv /error /score/text: text:2:[0-9]+: error: ' <<<"$out"
check "an unplayable note in /score/text is refused at its line and column, with the time it needs" \
    grep -qE "^recv /error /score/text: text:3:2: error: note 1: the right hand's previous stroke \(note 0\) is 0.150 s before; a legato mf stroke at 60 bpm needs [0-9.]+ s" <<<"$out"
check "a refused score leaves the loaded one in place" grep -qE ' score_notes 2 ' <<<"$out"

secret=$(realpath "$OUT/root/secret.txt")
out=$(client <<EOF
send /score/load s ../secret.txt
expect /error 1000
send /score/load s sub/../../secret.txt
expect /error 1000
send /score/load s $secret
expect /error 1000
send /score/load s escape.score
expect /error 1000
send /score/load s sub
expect /error 1000
send /score/load s missing.score
expect /error 1000
EOF
)
check "six path-escape and bad-path attempts are all refused" \
    test "$(grep -c '^recv /error /score/load: .*refused' <<<"$out")" -eq 6
check "a symbolic link out of the scores directory is refused: links are not followed" \
    grep -q 'escape.score: error: refused: a symbolic link' <<<"$out"

# Every /error path of the address space, one message each.
errors=(
    "/explode|unknown address"
    "/tempo s fast|wrong arguments"
    "/tempo f 1000|out of range"
    "/grip s russian|unknown grip"
    "/variation i 2|wrong arguments"
    "/location s edge|unknown location"
    "/dynamic s fff|unknown dynamic"
    "/hit s X|unknown hand"
    "/hit ss R karate|unknown variation"
    "/hit sss R legato nowhere|unknown location"
    "/hit ssss R legato rim loud|unknown dynamic"
    "/hit|wrong arguments"
    "/score/loop i 2|expected 0 or 1"
    "/tips f 0.5|wrong arguments"
    "/gains sff knee 1 1|unknown joint"
    "/gains sff elbow_flex -1 1|out of range"
    "/gains s elbow_flex|wrong arguments"
    "/subscribe i 70000|out of range"
    "/subscribe si left 9001|expected a numeric IPv4 address"
    "/subscribe f 9001.5|wrong arguments"
    "/unsubscribe i 9999|not subscribed"
    "/score/text s @33000:#|exceeds 32768 bytes"
    "/score/text s @45000:#|message of"
    "/ping i 1|wrong arguments"
)
check_errors "${errors[@]}"

script=""
for p in $(seq 40001 40009); do script+="send /subscribe i $p"$'\n'; done
script+=$'expect /error 1000\nsend /status\nexpect /status 1000\n'
for p in $(seq 40001 40009); do script+="send /unsubscribe i $p"$'\n'; done
out=$(client <<<"$script")
check "a ninth subscriber is refused" grep -q '^recv /error /subscribe: already 8 subscribers' <<<"$out"

out=$(client <<'EOF'
send /gains sff wrist_flex 3.5 0.2
send /gains/auto
send /grip s german
send /variation s accent
send /location i 1
expect /error 1000
send /dynamic s ff
send /tempo i 100
send /score/loop f 1
send /status
expect /status 1000
send /score/loop i 0
send /variation s legato
send /dynamic s mf
send /tempo f 90
EOF
)
check "defaults take ints or floats and show in /status" \
    grep -qE 'loop 1 .*variation accent .*dynamic ff tempo_bpm 100 ' <<<"$out"
check "a refused /location changes nothing" grep -qE 'location one_third ' <<<"$out"

out=$(client <<'EOF'
send /subscribe i $PORT
send /tips i 1
wait 500
send /tips i 0
wait 100
send /pose
expect /pose 1000
wait 100
send /unsubscribe i $PORT
EOF
)
tips=$(grep -c '^recv /tip right' <<<"$out")
check "/tips 1 streams /tip for each hand ($tips right-hand tips in 0.5 s)" test "$tips" -ge 20
check "/pose replies one message per arm with 15 coordinates" \
    test "$(grep -E '^recv /pose (left|right)( [-0-9.e]+){15}( dt_ms=.*)?$' <<<"$out" | wc -l)" -eq 2

out=$(client <<'EOF'
garbage 3
garbage 200
garbage 1400
send /ping
expect /pong 2000
EOF
)
check "packets that are not OSC do not stop the daemon" grep -qx 'recv /pong' <<<"$out"

out=$(client <<'EOF'
fuzz 3000 7
wait 300
send /score/stop
send /tips i 0
send /ping
expect /pong 3000
send /status
expect /status 20000
EOF
)
check "3000 random messages leave the daemon answering" grep -qx 'recv /pong' <<<"$out"
check "and its step loop still applies commands" grep -q '^recv /status state' <<<"$out"

stop_daemon
status=$stop_status
echo "# SIGTERM to exit: $stop_ms ms"
check "SIGTERM stops the daemon with exit status 0" test "$status" -eq 0
check "it logs how many steps were late when it stops" grep -q 'stopped after [0-9]* steps: [0-9]* late' "$OUT/serve.log"

# A stop signal while the loop plans a long score: the daemon does not wait
# for the planning to end.
start_daemon "$OUT/serve-busy-stop.log"
for _ in $(seq 16); do echo "R legato one_third"; echo "L accent rim"; done >"$OUT/root/scores/long.score"
printf 'send /score/load s long.score\nexpect /score/loaded 2000\nsend /score/play\nwait 30\n' | client >/dev/null
stop_daemon
status=$stop_status
echo "# SIGTERM while /score/play plans 32 notes, to exit: $stop_ms ms ($(tail -n 1 "$OUT/serve-busy-stop.log"))"
check "SIGTERM while the loop plans a score stops the daemon with exit status 0" test "$status" -eq 0
check "it says where it stopped" grep -qE 'stopped (after|while the step loop was busy in /score/play)' "$OUT/serve-busy-stop.log"

# A stop signal while a /grip's body is being built (off the step loop): the
# daemon gives the building up and shuts down the normal way.
start_daemon "$OUT/serve-grip-stop.log"
printf 'send /grip s french\nwait 60\n' | client >/dev/null
stop_daemon
status=$stop_status
echo "# SIGTERM while /grip builds its body, to exit: $stop_ms ms ($(tail -n 1 "$OUT/serve-grip-stop.log"))"
check "SIGTERM while a /grip body is being built stops the daemon with exit status 0" test "$status" -eq 0
check "and it shuts down normally, with its step counts" grep -q 'stopped after [0-9]* steps' "$OUT/serve-grip-stop.log"

start_daemon "$OUT/serve-int.log" --rate 500
kill -INT "$DPID"
wait "$DPID"
check "SIGINT stops the daemon with exit status 0" test $? -eq 0

"$DAEMON" serve --help >"$OUT/help.txt"
check "--help exits 0" test $? -eq 0
missing=""
for word in --port --bind --data --scores --rate --verbose /ping /subscribe /unsubscribe \
    /grip /variation /location /dynamic /tempo /hit /score/load /score/text /score/play \
    /score/stop /score/loop /gains /gains/auto /tips /status /pose /impact /contact/end /tip /error; do
    grep -q -- "$word" "$OUT/help.txt" || missing+=" $word"
done
check "--help lists every option and address${missing:+ (missing:$missing)}" test -z "$missing"
"$DAEMON" serve --bogus 2>/dev/null
check "an unknown option exits 2" test $? -eq 2
"$DAEMON" serve --rate 200 2>/dev/null
check "a rate out of range exits 2" test $? -eq 2
start_daemon "$OUT/serve-busy.log"
timeout -s KILL 10 "$DAEMON" serve --data data --port "$PORT" 2>"$OUT/serve-taken.log"
check "a port already taken exits 1" test $? -eq 1
kill -TERM "$DPID"
wait "$DPID"

[ "$failures" -eq 0 ]
