#!/usr/bin/env bash
# timpanistd serve's ready stance (/live/ready), with an independent client
# (python-osc): /status reports it; a /hit from the stance lands in a small
# fraction of the time a hit from the ready pose takes, measured in the same
# run (a ratio, not a timing limit: the machine is shared), at mf and pp;
# the stick is held higher at mf than at pp and goes back up after the
# rebound; timetagged hits from the stance still land at their timetags
# (within the 2 ms of daemon.sh); /live/ready 0 brings the ready pose back.
# Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-ready
mkdir -p "$OUT"
failures=0
DPID=""
trap '[ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null' EXIT

. tests/integration/lib.bash

use_python_osc
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }

: >"$OUT/serve.log"
timeout -s KILL 300 "$DAEMON" serve --port 0 --data data 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

"$PYTHON" - "$PORT" >"$OUT/ready.txt" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))

def subscribe():
    client.send("/subscribe", client.port)  # renews the 10 s lease

def hit_ms(hand):
    """/hit -> the hand's first /impact, ms (None without one)."""
    subscribe()
    start = time.monotonic()
    client.send("/hit", hand)
    while True:
        left = 5.0 - (time.monotonic() - start)
        item = client.receive(left) if left > 0 else None
        if item is None:
            return None
        if item[0] == "/impact" and item[1][0] == ("right" if hand == "R" else "left"):
            return (time.monotonic() - start) * 1e3

def tip_z(hand, seconds):
    """The hand's last /tip height over seconds, m."""
    z = None
    for _, address, args in client.collect(seconds):
        if address == "/tip" and args[0] == hand:
            z = args[3]
    return z

subscribe()
client.send("/tips", 1)
rest_z = tip_z("right", 1.0)
print("ready_before", client.status()["ready"])
print("rest_z", rest_z)
for dynamic in ("mf", "pp"):
    client.send("/dynamic", dynamic)
    client.send("/live/ready", 0)
    client.collect(1.0)
    full = []
    for i in range(3):
        client.collect(0.4)
        full.append(hit_ms("RL"[i % 2]))
    client.send("/live/ready", 1.0)  # a float, as Pd sends it
    stance_z = tip_z("right", 1.0)
    ready = []
    for i in range(6):
        client.collect(0.3 + 0.1 * i)
        ready.append(hit_ms("RL"[i % 2]))
    after_z = tip_z("right", 1.2)
    print(dynamic + "_full_min", min(x for x in full if x) if all(full) else -1)
    print(dynamic + "_ready_max", max(ready) if all(ready) else -1)
    print(dynamic + "_stance_z", stance_z)
    print(dynamic + "_after_z", after_z)
status = client.status()
print("ready_status", status["ready"])
print("preparation_ms_legato", status["preparation_ms_legato"])

# two hits of one hand at once from the stance: the second is refused, and
# its /error says when the hand is free
subscribe()
client.collect(0.5)
client.send("/hit", "R")
client.send("/hit", "R")
error = client.expect("/error", 2.0)
print("refused", 1 if error and "free from" in str(error) else 0)
client.collect(1.0)

# timetagged hits from the stance (pp, the last dynamic), hands alternating
before = client.status()["timetag_hits"]
for i in range(4):
    subscribe()
    client.send_content(tposc.bundle(time.time() + 1.0, tposc.message("/hit", "LR"[i % 2])))
    client.expect("/impact", 3.0)
    client.collect(0.5)
status = client.status()
print("timetag_hits", status["timetag_hits"] - before)
print("timetag_worst_ms", status["timetag_worst_ms"])

client.send("/live/ready", 0)
print("off_z", tip_z("right", 1.2))
print("ready_after", client.status()["ready"])
client.send("/tips", 0)
client.send("/unsubscribe", client.port)
EOF
R=$OUT/ready.txt
echo "# ready stance: $(tr '\n' ' ' <"$R")"
check "/status says ready 0 before /live/ready" test "$(value ready_before "$R")" = 0
check "and ready 1 after /live/ready 1.0" test "$(value ready_status "$R")" = 1
check "and /status's preparation_ms falls to the downstroke ($(value preparation_ms_legato "$R") ms)" \
    awk -v v="$(value preparation_ms_legato "$R")" 'BEGIN { exit !(v > 0 && v < 200) }'
for dynamic in mf pp; do
    full=$(value ${dynamic}_full_min "$R") ready=$(value ${dynamic}_ready_max "$R")
    check "at $dynamic every hit from the stance takes under a quarter of a hit from the ready pose (worst $ready ms, best $full ms without)" \
        awk -v r="$ready" -v f="$full" 'BEGIN { exit !(r > 0 && f > 0 && r < 0.25 * f) }'
    check "at $dynamic the stick is held raised above the ready pose" \
        awk -v s="$(value ${dynamic}_stance_z "$R")" -v z="$(value rest_z "$R")" 'BEGIN { exit !(s > z + 0.005) }'
    check "at $dynamic the stick goes back up to the stance after the rebound (within 1 cm)" \
        awk -v s="$(value ${dynamic}_stance_z "$R")" -v a="$(value ${dynamic}_after_z "$R")" \
        'BEGIN { d = s - a; exit !(d < 0.01 && d > -0.01) }'
done
check "the stick is held higher at mf than at pp" \
    awk -v m="$(value mf_stance_z "$R")" -v p="$(value pp_stance_z "$R")" 'BEGIN { exit !(m > p + 0.02) }'
check "a second hit of a hand at once from the stance is refused, saying when the hand is free" \
    test "$(value refused "$R")" = 1
check "timetagged hits from the stance are all played ($(value timetag_hits "$R") of 4)" \
    test "$(value timetag_hits "$R")" = 4
check "and land at their timetags within 2 ms (worst $(value timetag_worst_ms "$R") ms)" \
    awk -v v="$(value timetag_worst_ms "$R")" 'BEGIN { exit !(v != "" && v >= -2 && v <= 2) }'
check "/live/ready 0 brings the stick back to the ready pose and /status to ready 0" \
    awk -v o="$(value off_z "$R")" -v z="$(value rest_z "$R")" -v r="$(value ready_after "$R")" \
    'BEGIN { d = o - z; exit !(r == 0 && d < 0.005 && d > -0.005) }'
exit $((failures > 0))
