#!/usr/bin/env bash
# timpanistd serve and who gets what, with an independent client
# (python-osc): replies to a sender that has not subscribed are bounded by
# what it sent plus a small allowance (no amplification: one 16 KB bundle
# of 1000 /status), subscribers only at unicast addresses, a host may only
# unsubscribe its own subscriptions (unless --unsubscribe-others), dead
# subscribers' ports are dropped after a few refusals and unrenewed
# subscriptions lapse, and /status lists the subscribers. Prints "ok NAME" /
# "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-replies
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; }
trap cleanup EXIT

. tests/integration/lib.bash

use_python_osc
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }

start_daemon() {
    local log=$1
    shift
    : >"$log"
    timeout -s KILL 120 "$DAEMON" serve --port 0 --data data "$@" 2>"$log" &
    DPID=$!
    PORT=$(listening_port "$log" "$DPID")
}

start_daemon "$OUT/serve.log"
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

"$PYTHON" - "$PORT" >"$OUT/amplification.txt" <<'EOF'
import sys, time
import tposc
port = int(sys.argv[1])
def bytes_back(client, seconds):
    total = count = 0
    end = time.monotonic() + seconds
    client.sock.settimeout(0.05)
    while time.monotonic() < end:
        try:
            total += len(client.sock.recv(65536))
            count += 1
        except Exception:
            pass
    return total, count
one = tposc.Client(port)
print("single_status", 1 if one.status() else 0)
time.sleep(2.5)  # the allowance refills
flood = tposc.Client(port)
bundle = tposc.bundle(0, *[tposc.message("/status") for _ in range(1000)])
flood.send_content(bundle)
sent = len(bundle.dgram)
back, replies = bytes_back(flood, 2.0)
print("bundle_bytes", sent)
print("reply_bytes", back)
print("replies", replies)
print("ratio %.3f" % (back / sent))
subscribed = tposc.Client(port)
subscribed.send("/subscribe", subscribed.port)
time.sleep(0.2)
subscribed.send_content(bundle)
back_s, replies_s = bytes_back(subscribed, 2.0)
print("subscribed_reply_bytes", back_s)
print("subscribed_replies", replies_s)
subscribed.send("/unsubscribe", subscribed.port)
s = one.status()
print("withheld", s["replies_withheld"] if s else -1)
EOF
A=$OUT/amplification.txt
echo "# one ${ABYTES:=$(value bundle_bytes "$A")}-byte bundle of 1000 /status from a sender not subscribed:" \
    "$(value replies "$A") replies, $(value reply_bytes "$A") bytes back (ratio $(value ratio "$A"));" \
    "from a subscriber: $(value subscribed_replies "$A") replies, $(value subscribed_reply_bytes "$A") bytes"
check "a single /status from a sender not subscribed is answered" test "$(value single_status "$A")" = 1
# what it sent, the 8 KiB allowance and 2 s of its 4 KiB/s refill
check "a bundle of 1000 /status from a sender not subscribed brings back no more than it sent and the allowance ($(value reply_bytes "$A") of $(value bundle_bytes "$A") bytes)" \
    test "$(value reply_bytes "$A")" -le $(($(value bundle_bytes "$A") + 8192 + 2 * 4096 + 1024))
check "the replies held back are counted ($(value withheld "$A"))" test "$(value withheld "$A")" -gt 0
check "a subscriber's replies are not held back ($(value subscribed_replies "$A") replies)" \
    test "$(value subscribed_reply_bytes "$A")" -gt "$(value reply_bytes "$A")"

"$PYTHON" - "$PORT" >"$OUT/subscribers.txt" <<'EOF'
import socket, sys, time
import tposc
port = int(sys.argv[1])
client = tposc.Client(port)
for host in ("0.0.0.0", "0.1.2.3", "255.255.255.255", "224.0.0.1", "239.255.255.250", "240.0.0.1"):
    client.send("/subscribe", host, 9999)
    print("refused", host, client.expect("/error", 2.0))
# another host's subscription: 127.0.0.2 subscribed from here, then removed
client.send("/subscribe", "127.0.0.2", 9998)
time.sleep(0.1)
client.send("/unsubscribe", "127.0.0.2", 9998)
print("other", client.expect("/error", 2.0))
# ports that refuse datagrams: clients that have gone
dead = []
for _ in range(8):
    gone = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gone.bind(("127.0.0.1", 0))
    dead.append(gone.getsockname()[1])
    gone.close()
client.send("/unsubscribe", "127.0.0.2", 9998)  # (refused above; it lapses by itself)
for p in dead[:7]:
    client.send("/subscribe", p)
time.sleep(0.2)
s = client.status()
print("listed", s["subscribers"], sorted(s.get("subscriber", [])) if isinstance(s.get("subscriber"), list) else s.get("subscriber"))
client.send("/subscribe", dead[7])
print("ninth", client.expect("/error", 1.0))
# a hit sends events to every one of them: the dead ports refuse and go
client.send("/tips", 1)
time.sleep(1.0)
client.send("/tips", 0)
s = client.status()
print("after_events", s["subscribers"], s["subscribers_dropped_refusing"])
client.send("/subscribe", client.port)
print("ninth_after", client.expect("/error", 1.0))
client.send("/unsubscribe", client.port)
# a subscription not renewed lapses within the lease (10 s), a renewed one stays
listener = tposc.Client(port)
listener.send("/subscribe", listener.port)
renewed = tposc.Client(port)
start = time.monotonic()
while time.monotonic() - start < 11.0:
    renewed.send("/subscribe", renewed.port)
    time.sleep(1.0)
s = client.status()
names = s.get("subscriber", [])
names = names if isinstance(names, list) else [names]
print("lapsed", s["subscribers_lapsed"] >= 1 and ("127.0.0.1:%d" % listener.port) not in names)
print("renewed", ("127.0.0.1:%d" % renewed.port) in names)
renewed.send("/unsubscribe", renewed.port)
EOF
S=$OUT/subscribers.txt
for host in 0.0.0.0 0.1.2.3 255.255.255.255 224.0.0.1 239.255.255.250 240.0.0.1; do
    check "/subscribe to $host is refused: not a unicast address" \
        grep -q "^refused $host \[.*expected a unicast address" "$S"
done
check "a host may not unsubscribe another host's subscription" grep -q "^other \[.*another host's subscription" "$S"
check "/status lists the subscribers (8 of them, by host:port)" \
    grep -qE "^listed 8 \['127\.0\.0\.1:[0-9]+'.*'127\.0\.0\.2:9998'\]" "$S"
check "a ninth is refused while 8 are there" grep -q "^ninth \[.*already 8 subscribers" "$S"
check "subscribers whose ports refuse datagrams are dropped after a few sends (all 8)" \
    grep -q "^after_events 0 8$" "$S"
check "and a new subscriber then finds a slot" grep -q "^ninth_after None" "$S"
check "a subscription not renewed within 10 s lapses" grep -q "^lapsed True" "$S"
check "one renewed every second stays" grep -q "^renewed True" "$S"
stop_daemon
DPID=""

start_daemon "$OUT/serve-others.log" --unsubscribe-others
out=$("$PYTHON" - "$PORT" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
client.send("/subscribe", "127.0.0.2", 9998)
time.sleep(0.1)
client.send("/unsubscribe", "127.0.0.2", 9998)
print(client.expect("/error", 1.0), client.status()["subscribers"])
EOF
)
check "with --unsubscribe-others a host may ($out)" test "$out" = "None 0"
stop_daemon
DPID=""

[ "$failures" -eq 0 ]
