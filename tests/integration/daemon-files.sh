#!/usr/bin/env bash
# timpanistd serve and the files a client names: /score/load raced by a
# process that swaps the score between a file and a symbolic link to a file
# outside, and between a file and a FIFO, while an independent client
# (python-osc) loads it again and again; a hard link to a file outside; and
# a FIFO in the gesture database at startup. No load may show the outside
# file's text, none may block the OSC thread (/ping answers meanwhile), and
# SIGTERM stops the daemon afterwards. Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-files
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; rm -rf "$OUT/root" "$OUT/data"; }
trap cleanup EXIT

. tests/integration/lib.bash

use_python_osc

rm -rf "$OUT/root"
mkdir -p "$OUT/root/scores"
printf 'SECRETWORD of a file outside the scores directory\n' >"$OUT/root/outside.txt"
printf 'tempo 120\nR legato one_third\n' >"$OUT/root/scores/x.score"
ln "$OUT/root/outside.txt" "$OUT/root/scores/hard.score"

: >"$OUT/serve.log"
timeout -s KILL 120 "$DAEMON" serve --port 0 --data data --scores "$OUT/root/scores" 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

# race KIND SECONDS: swaps scores/x.score between a regular file and KIND
# (link: a symbolic link to ../outside.txt; fifo: a FIFO) by rename(2)
# while the client sends /score/load x.score 20 000 times at most, one
# waiting for the reply of the one before, with a /ping every 20th; prints
# the figures as "key value" lines.
race() {
    "$PYTHON" - "$PORT" "$OUT/root/scores" "$1" "$2" <<'EOF'
import os, sys, threading, time
import tposc

port, scores, kind, seconds = int(sys.argv[1]), sys.argv[2], sys.argv[3], float(sys.argv[4])
target = os.path.join(scores, "x.score")
stop = threading.Event()

def swap():
    n = 0
    while not stop.is_set():
        n += 1
        tmp = os.path.join(scores, ".swap-%d" % (n % 2))
        if n % 2:
            if kind == "link":
                os.symlink("../outside.txt", tmp)
            else:
                os.mkfifo(tmp)
        else:
            with open(tmp, "w") as f:
                f.write("tempo 120\nR legato one_third\n")
        os.rename(tmp, target)

racer = threading.Thread(target=swap)
racer.start()
client = tposc.Client(port)
# subscribed, so that its thousands of replies are not held back as a
# stranger's would be (osc_budget.h)
client.send("/subscribe", client.port)
loads = leaks = loaded = refused = unanswered = 0
pings = []
end = time.monotonic() + seconds
while time.monotonic() < end and loads < 20000:
    loads += 1
    client.send("/score/load", "x.score")
    got = None
    deadline = time.monotonic() + 2.0
    while got is None and time.monotonic() < deadline:
        item = client.receive(deadline - time.monotonic())
        if item and item[0] in ("/score/loaded", "/error"):
            got = item
    if got is None:
        unanswered += 1
    elif got[0] == "/score/loaded":
        loaded += 1
    else:
        refused += 1
        leaks += "SECRETWORD" in str(got[1])
    if loads % 1000 == 0:
        client.send("/subscribe", client.port)
    if loads % 20 == 0:
        ms = client.ping_ms(2.0)
        pings.append(ms if ms is not None else float("inf"))
stop.set()
racer.join()
client.send("/unsubscribe", client.port)
pings.sort()
print("loads", loads)
print("loaded", loaded)
print("refused", refused)
print("unanswered", unanswered)
print("leaks", leaks)
print("pings", len(pings))
print("ping_p50_ms %.3f" % pings[len(pings) // 2])
print("ping_max_ms %.3f" % pings[-1])
EOF
}
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }

for kind in link fifo; do
    F=$OUT/race-$kind.txt
    race "$kind" 8 >"$F"
    echo "# /score/load raced against a $kind swap for 8 s: $(value loads "$F") loads," \
        "$(value loaded "$F") loaded, $(value refused "$F") refused," \
        "$(value leaks "$F") showing the outside file, $(value unanswered "$F") unanswered;" \
        "/ping meanwhile p50 $(value ping_p50_ms "$F") ms, max $(value ping_max_ms "$F") ms"
    check "a $kind swap raced against $(value loads "$F") loads: no load shows the outside file" \
        test "$(value leaks "$F")" = 0
    check "every load of the $kind race is answered ($(value unanswered "$F") not)" \
        test "$(value unanswered "$F")" = 0
    check "the $kind race both loaded and refused (the swap really raced)" \
        test "$(value loaded "$F")" -gt 0 -a "$(value refused "$F")" -gt 0
    check "/ping was answered throughout the $kind race (max $(value ping_max_ms "$F") ms, 10x a 50 ms bound allowed)" \
        awk -v v="$(value ping_max_ms "$F")" 'BEGIN { exit !(v != "" && v < 500) }'
done

out=$("$PYTHON" - "$PORT" "$(realpath "$OUT/root/outside.txt")" <<'EOF'
import os, sys, threading, time
import tposc
client = tposc.Client(int(sys.argv[1]))
for name in ("hard.score", "fifo.score", sys.argv[2], "../outside.txt"):
    client.send("/score/load", name)
    print(name, client.expect("/error", 2.0))
EOF
)
check "a hard link to a file outside is refused (several names)" \
    grep -q "^hard.score .*refused: a file with several names" <<<"$out"
check "and its text is not shown" test "$(grep -c SECRETWORD <<<"$out")" -eq 0

# A FIFO left in scores/ with a writer of 50 MB waiting on it: refused at
# once, nothing read.
rm -f "$OUT/root/scores/x.score"
mkfifo "$OUT/root/scores/x.score"
(timeout -s KILL 20 head -c 50000000 /dev/zero >"$OUT/root/scores/x.score" 2>/dev/null) &
writer=$!
out=$("$PYTHON" - "$PORT" <<'EOF'
import sys, time
import tposc
client = tposc.Client(int(sys.argv[1]))
start = time.monotonic()
client.send("/score/load", "x.score")
reply = client.expect("/error", 5.0)
print("reply_ms %.1f" % ((time.monotonic() - start) * 1e3), reply)
print("ping_ms", client.ping_ms(2.0))
EOF
)
kill "$writer" 2>/dev/null
wait "$writer" 2>/dev/null
echo "# a FIFO with a writer waiting: $out" | tr '\n' ' '
echo
check "a FIFO with a writer is refused at once as not a regular file" \
    grep -q "refused: not a regular file" <<<"$out"
check "and /ping is answered after it" grep -qE "^ping_ms [0-9.]+$" <<<"$out"

stop_daemon
DPID=""
check "SIGTERM after the races stops the daemon with exit status 0 ($stop_ms ms)" test "$stop_status" -eq 0

# A FIFO in place of a unit's BVH file, and one in place of index.tsv: the
# daemon refuses the database at once (exit status 2) instead of hanging.
rm -rf "$OUT/data"
mkdir -p "$OUT/data"
cp -r data/gestures "$OUT/data/gestures"
bvh=$(ls "$OUT/data/gestures" | grep '\.bvh$' | head -n 1)
rm "$OUT/data/gestures/$bvh"
mkfifo "$OUT/data/gestures/$bvh"
timeout -s KILL 20 "$DAEMON" serve --port 0 --data "$OUT/data" 2>"$OUT/serve-fifo-bvh.log"
status=$?
check "a FIFO among the gesture database's files: startup refuses it with exit status 2 ($status)" \
    test "$status" -eq 2
check "naming the file and why" grep -q "cannot open $bvh: refused: not a regular file" "$OUT/serve-fifo-bvh.log"
rm "$OUT/data/gestures/index.tsv"
mkfifo "$OUT/data/gestures/index.tsv"
timeout -s KILL 20 "$DAEMON" serve --port 0 --data "$OUT/data" 2>"$OUT/serve-fifo-index.log"
status=$?
check "a FIFO as the database's index.tsv: exit status 2 at once ($status)" test "$status" -eq 2

# A database without the units the live strokes are made from (no
# one_third, no legato): bad input, exit status 2, saying what is missing.
rm "$OUT/data/gestures/index.tsv" "$OUT/data/gestures/$bvh"
cp "data/gestures/$bvh" "$OUT/data/gestures/$bvh"
{ head -n 1 data/gestures/index.tsv; grep -v 'legato\|one_third' data/gestures/index.tsv | tail -n +2; } \
    >"$OUT/data/gestures/index.tsv"
timeout -s KILL 60 "$DAEMON" serve --port 0 --data "$OUT/data" 2>"$OUT/serve-no-units.log"
status=$?
check "a gesture database without usable default units: exit status 2 ($status)" test "$status" -eq 2
check "saying which units it lacks" grep -q "index.tsv: error: .*no one_third unit" "$OUT/serve-no-units.log"

[ "$failures" -eq 0 ]
