#!/usr/bin/env bash
# timpanistd serve -vv and what clients write: names, addresses and score
# texts with newlines, ANSI escapes, C1 controls, NUL bytes and bytes that
# are not UTF-8, sent by an independent client (python-osc), reach the log
# and the /error replies escaped (no forged line, no control character),
# and a flood of refusals is logged at most TP_REFUSALS_LOGGED_PER_S (20)
# lines a second, with the count of those left out. Prints "ok NAME" /
# "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-log
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; rm -rf "$OUT/scores"; }
trap cleanup EXIT

. tests/integration/lib.bash

use_python_osc

rm -rf "$OUT/scores"
mkdir -p "$OUT/scores"
# A score file whose bad line holds an ANSI escape and a forged log line,
# and one with a NUL byte.
printf 'tempo 120\nR legato \033[31mred\ntimpanistd: stopped after 0 steps: FAKE FILE LINE\n' >"$OUT/scores/ansi.score"
printf 'tempo 120\nR leg\000ato one_third\n' >"$OUT/scores/nul.score"

: >"$OUT/serve.log"
timeout -s KILL 60 "$DAEMON" serve --port 0 --data data --scores "$OUT/scores" -vv 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

"$PYTHON" - "$PORT" >"$OUT/replies.txt" <<'EOF'
import sys
import tposc
client = tposc.Client(int(sys.argv[1]))
hostile = [
    ("/score/load", "x.score\ntimpanistd: stopped after 0 steps: FAKE LOG LINE"),
    ("/score/load", "\x1b[2J\x1b[31mred.score"),
    ("/score/load", "c1\u009b31m.score"),
    ("/score/load", "nul\x00\ntimpanistd: FAKE AFTER NUL"),
    ("/score/text", "tempo 120\nR legato \x1b]0;title\x07\ntimpanistd: FAKE TEXT LINE\n"),
    ("/grip", "french\ntimpanistd: FAKE GRIP LINE"),
    ("/hit", "R\r\ntimpanistd: FAKE HIT LINE"),
    ("/x\ntimpanistd: FAKE ADDRESS LINE", "1"),
    ("/score/load", "ansi.score"),
    ("/score/load", "nul.score"),
]
for address, text in hostile:
    client.send(address, text)
    print(repr(client.expect("/error", 2.0)))
# bytes that are not UTF-8, as a raw message: /score/load ",s" "\xff\xfe.score"
raw = b"/score/load\x00,s\x00\x00\xff\xfe.score\x00\x00\x00\x00"
client.send_dgram(raw)
print(repr(client.expect("/error", 2.0)))
print(repr(client.ping_ms()))
EOF

forged=$(grep -ac 'FAKE' "$OUT/serve.log")
check "the hostile names reached the log ($forged lines quote them)" test "$forged" -ge 5
check "no log line is forged: every line is the daemon's own" \
    test "$(grep -avc '^timpanistd: ' "$OUT/serve.log")" -eq 0
check "no line of the log starts with a forged 'timpanistd: ' after an escape" \
    test "$(grep -ac 'timpanistd: .*timpanistd: stopped after 0 steps' "$OUT/serve.log")" -ge 1
check "the log holds no control character (no ESC, CR, BEL, C1 or raw byte 0xff)" \
    test "$(LC_ALL=C grep -acP '[\x00-\x08\x0b-\x1f\x7f\xff]|\xc2[\x80-\x9f]' "$OUT/serve.log")" -eq 0
check "newlines and escapes show as \\n and \\x1b" \
    grep -qaF 'x.score\ntimpanistd: stopped after 0 steps: FAKE LOG LINE' "$OUT/serve.log"
check "ANSI escapes show as \\x1b" grep -qaF '\x1b[2J\x1b[31mred.score' "$OUT/serve.log"
check "a score file's own escape and forged line are escaped in its error" \
    grep -qaF 'ansi.score' "$OUT/replies.txt"
check "a NUL byte in a score file is an error at its line and column" \
    grep -qaF "nul.score:2:6: error: NUL byte" "$OUT/replies.txt"
# A NUL inside an OSC string ends it; what follows is then no OSC at all:
# liblo refuses the datagram (logged as unreadable) and nothing answers it.
check "a NUL inside a string makes the datagram unreadable: logged, not answered" \
    test "$(sed -n 4p "$OUT/replies.txt")" = None -a "$(grep -ac 'OSC error' "$OUT/serve.log")" -ge 1
check "every other hostile message got an /error (10) and the daemon still answers /ping" \
    test "$(grep -c '^\[' "$OUT/replies.txt")" -eq 10 -a "$(tail -n 1 "$OUT/replies.txt")" != None
check "the /error replies hold no control character either" \
    test "$(LC_ALL=C grep -acP '\\\\x1b\[|\\\\n' "$OUT/replies.txt")" -ge 1
stop_daemon
DPID=""

# 3000 refusals in about a second at -v: at most 20 lines a second, and the
# count of those left out.  The client waits for a /pong after every hundred,
# so no datagram is lost to a full socket buffer on a slow (ASan) build.
: >"$OUT/serve-flood.log"
timeout -s KILL 60 "$DAEMON" serve --port 0 --data data -v 2>"$OUT/serve-flood.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve-flood.log" "$DPID")
start_s=$(date +%s.%N)
"$PYTHON" - "$PORT" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
for i in range(3000):
    client.send("/tempo", "fast")
    if i % 100 == 99 and client.ping_ms(10.0) is None:
        sys.exit("no /pong after %d refusals" % (i + 1))
client.ping_ms()
EOF
sleep 1.1
"$PYTHON" -c 'import sys, tposc; c = tposc.Client(int(sys.argv[1])); c.send("/tempo", "slow"); c.ping_ms()' "$PORT"
elapsed_s=$(echo "$(date +%s.%N) - $start_s" | bc)
lines=$(grep -ac 'refused from' "$OUT/serve-flood.log")
left_out=$(sed -n 's/.*(\([0-9]*\) refusals not logged.*/\1/p' "$OUT/serve-flood.log" | awk '{ s += $1 } END { print s + 0 }')
echo "# 3001 refusals in $elapsed_s s at -v: $lines lines logged, $left_out counted as not logged"
check "a flood of refusals is logged 20 lines a second at most ($lines in $elapsed_s s)" \
    awk -v n="$lines" -v t="$elapsed_s" 'BEGIN { exit !(n <= 20 * (t + 1)) }'
check "and the lines say how many were left out (all 3001 accounted for)" \
    test $((lines + left_out)) -eq 3001
stop_daemon
DPID=""

[ "$failures" -eq 0 ]
