#!/usr/bin/env bash
# timpanistd serve with a set of drums, from an independent client
# (python-osc): one /drum per drum on subscribing, after /drums and after a
# /score/text with a drums line; /tune's /drum once the pedal has moved (its
# delay measured against the pedal's time) and a /hit on the drum before
# then refused; /hit on a pitch and on @DRUM playing the front drum of a
# three-drum set, its /impact carrying the drum and its tuning; every
# refusal answered with an /error that says why. Prints "ok NAME" /
# "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-drums
mkdir -p "$OUT"
failures=0
DPID=""

cleanup() { [ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null; }
trap cleanup EXIT

. tests/integration/lib.bash

use_python_osc

: >"$OUT/serve.log"
timeout -s KILL 150 "$DAEMON" serve --port 0 --data data 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

# Prints one line per finding: "KEY VALUE...".
"$PYTHON" - "$PORT" >"$OUT/drums.txt" 2>"$OUT/drums.err" <<'EOF'
import sys, time
import tposc

client = tposc.Client(int(sys.argv[1]))

def drums_within(seconds, count):
    """The /drum messages (index, size, pitch, x, y) of the next `seconds`,
    up to count of them."""
    got, end = [], time.monotonic() + seconds
    while len(got) < count and time.monotonic() < end:
        args = client.expect("/drum", end - time.monotonic())
        if args is not None:
            got.append(args)
    return got

def show(key, drums):
    print(key, len(drums), " ".join("%d:%g:%.2f:%.3f:%.3f" % tuple(d) for d in drums))

def renew():
    """Renews the subscription within the daemon's lease (not a new one:
    no /drum for it)."""
    client.send("/subscribe", client.port)

def error_for(address, *args):
    renew()
    client.send(address, *args)
    reply = client.expect("/error", 3.0)
    print("error", address, *args, "|", reply[0] if reply else "none")

def impact_after(address, *args):
    renew()
    client.send(address, *args)
    impact = client.expect("/impact", 5.0)
    print("impact", address, *args, "|", *(impact or ["none"]))

client.send("/subscribe", client.port)
show("subscribed", drums_within(2.0, 5))

client.send("/drums", "29:F2 26:A2 23:D3")
show("drums", drums_within(3.0, 3))
status = client.status()
print("status_drums", status.get("drums"), status.get("setup"), *status.get("drum", []))

client.send("/drums", "29:F2 26:A2 23:D3", "german")
show("german", drums_within(3.0, 3))

impact_after("/hit", "R", "legato", "one_third", "mf", "A2")
time.sleep(0.6)
impact_after("/hit", "L", "@2")
time.sleep(0.6)
impact_after("/hit", "R", "@26")
time.sleep(0.6)
impact_after("/hit", "L", "110Hz")
time.sleep(0.6)

# The pedal: 26" from A2 to B2, two semitones.
renew()
sent = time.monotonic()
client.send("/tune", 2.0, "B2")
error_for("/hit", "R", "B2")
got = drums_within(5.0, 1)
print("tune_delay_ms %.1f" % ((time.monotonic() - sent) * 1e3))
show("tuned", got)
status = client.status()
print("status_tuned", *status.get("drum", []), *status.get("drum_pitch_hz", []))
impact_after("/hit", "R", "B2")
time.sleep(0.6)
sent = time.monotonic()
client.send("/tune", 2, 110.0)
show("tuned_hz", drums_within(5.0, 1))
print("tune_hz_delay_ms %.1f" % ((time.monotonic() - sent) * 1e3))

error_for("/hit", "R", "C3")
error_for("/hit", "R", "@7")
impact_after("/hit", "R", "@1")
time.sleep(0.6)
impact_after("/hit", "L", "@3")
time.sleep(0.6)
error_for("/hit", "R", "legato", "H2")
error_for("/hit", "R", "Cx2")
error_for("/tune", 9, "A2")
error_for("/tune", 2, "C5")
error_for("/tune", 2, "Bogus")
error_for("/tune", 2.5, "A2")
error_for("/drums", "40:A2")
error_for("/drums", "26:A2", "sideways")
error_for("/drums", "26:A2\nR legato one_third")
client.send("/hit", "R", "@2")
error_for("/drums", "26:A2")
error_for("/tune", 2, "Bb2")
time.sleep(1.5)

renew()
client.send("/score/text", "drums 29:F2 26:Bb2 23:D3\nR legato one_third mf 1 Bb2\n")
show("score_text", drums_within(5.0, 3))
client.send("/score/play")
impact = client.expect("/impact", 6.0)
print("score_impact", *(impact or ["none"]))
client.send("/unsubscribe", client.port)
EOF
R=$OUT/drums.txt
cat "$OUT/drums.err" >&2
line() { grep -m1 "^$1 " "$R"; }
# an /impact's drum and pitch_hz: its 9th and 10th arguments
impact_drum() { grep -m1 -F "impact $1 |" "$R" | awk -F'|' '{split($2, a, " "); printf "%d %.2f\n", a[9], a[10]}'; }
echo "# $(line tune_delay_ms), $(line tune_hz_delay_ms) (pedal time 700 ms for two semitones)"

check "a new subscriber gets one /drum: the default 26-inch drum at 150 Hz in front" \
    grep -qx 'subscribed 1 1:26:150.00:0.000:0.000' <(line subscribed)
check "/drums sends each subscriber one /drum per drum, the 26-inch in front" \
    grep -qE '^drums 3 1:29:87.31:[-0-9.]+:-[0-9.]+ 2:26:110.00:0.000:0.000 3:23:146.83:[-0-9.]+:[0-9.]+$' <(line drums)
check "the german setup puts drum 1 (the low one) on the right" \
    grep -qE '^german 3 1:29:87.31:[-0-9.]+:[0-9.]+ 2:26:110.00:0.000:0.000 3:23:146.83:[-0-9.]+:-[0-9.]+$' <(line german)
check "/status reports the set and each drum's tuning" \
    grep -qx 'status_drums 3 american 1:29:F2 2:26:A2 3:23:D3' <(line status_drums)
check "/hit ... A2 plays drum 2 at 110 Hz" test "$(impact_drum '/hit R legato one_third mf A2')" = "2 110.00"
check "/hit L @2 plays drum 2" test "$(impact_drum '/hit L @2')" = "2 110.00"
check "/hit R @26 plays the 26-inch drum" test "$(impact_drum '/hit R @26')" = "2 110.00"
check "/hit L 110Hz plays the drum tuned to 110 Hz" test "$(impact_drum '/hit L 110Hz')" = "2 110.00"
check "a /hit on a drum whose pedal moves is refused, saying when it is ready" \
    grep -qE '^error /hit R B2 \| /hit: drum 2 is being retuned to B2: it is ready at [0-9.]+ s \(in [0-9]+ ms\)' "$R"
check "/tune's /drum comes once the pedal has moved, with the new pitch" \
    grep -qx 'tuned 1 2:26:123.47:0.000:0.000' <(line tuned)
delay=$(line tune_delay_ms | awk '{print $2}')
check "that /drum comes no earlier than the pedal's 700 ms, and within 2 s" \
    awk -v d="$delay" 'BEGIN { exit !(d >= 690 && d < 2000) }'
check "/status then reports the new tuning" \
    grep -qE '^status_tuned 1:29:F2 2:26:B2 3:23:D3 87.3[0-9]* 123.4[0-9]* 146.8' <(line status_tuned)
check "a /hit on the retuned pitch plays drum 2 at it" test "$(impact_drum '/hit R B2')" = "2 123.47"
check "/tune i drum, f hz retunes too" grep -qx 'tuned_hz 1 2:26:110.00:0.000:0.000' <(line tuned_hz)
err() { grep -m1 -F "error $1 |" "$R"; }
check "/hit on a pitch no drum is tuned to: /error naming the tunings" \
    grep -qF 'no drum is tuned to C3 (130.81 Hz): the drums are 1: F2, 2: A2, 3: D3' <(err '/hit R C3')
check "/hit @7 on a set of 3: /error" grep -qF 'no drum 7 in the set of 3' <(err '/hit R @7')
check "/hit R @1 plays drum 1: the torso turns to it" \
    test "$(impact_drum '/hit R @1')" = "1 87.31"
check "/hit L @3 then plays drum 3, on the right" test "$(impact_drum '/hit L @3')" = "3 146.83"
check "/hit with a word that is no pitch: /error" grep -qF "unknown location 'H2'" <(err '/hit R legato H2')
check "/hit with a malformed pitch: /error" grep -qF "pitch 'Cx2': expected a note name" <(err '/hit R Cx2')
check "/tune on a drum not in the set: /error" grep -qF 'no drum 9 in the set of 3' <(err '/tune 9 A2')
check "/tune outside the drum's range: /error with the range" \
    grep -qF "C5 (523.25 Hz) is outside drum 2's range: a 26-inch drum plays A2..F3" <(err '/tune 2 C5')
check "/tune with a word that is no pitch: /error" grep -qF "pitch 'Bogus'" <(err '/tune 2 Bogus')
check "/tune with a drum number that is not whole: /error" grep -qF '/tune: wrong arguments' <(err '/tune 2.5 A2')
check "/drums with a size out of range: /error with the column" \
    grep -qE '/drums: spec:1:[0-9]+: error: .*40' <(err '/drums 40:A2')
check "/drums with an unknown setup: /error" grep -qF "unknown setup 'sideways'" <(err '/drums 26:A2 sideways')
check "/drums with more than one line: /error" grep -qF '/drums: expected SIZE:PITCH' "$R"
check "/drums while a live stroke is to come: /error" \
    grep -qF 'live strokes are still to come: wait for them or send /hit/clear' <(err '/drums 26:A2')
check "/tune while a live stroke is to come on the drum: /error" \
    grep -qF 'live strokes are still to come on drum 2' <(err '/tune 2 Bb2')
check "/score/text with a drums line sends its set's /drum messages" \
    grep -qE '^score_text 3 1:29:87.31:[-0-9.:]+ 2:26:116.54:0.000:0.000 3:23:146.83:' <(line score_text)
check "the score's note plays on its drum at its pitch" \
    grep -qE '^score_impact right( [-0-9.e]+){6} 0 2 116.54' <(line score_impact)

kill -TERM "$DPID"
wait "$DPID"
DPID=""
exit $((failures > 0))
