#!/usr/bin/env bash
# timpanistd serve's live roll (/roll), with an independent client
# (python-osc): a 2 s roll at mf is even in time and in force, hands
# alternating, with no second contact within 30 ms of a stroke and no
# watchdog reset; after /roll 0 at most the stroke in flight lands, within
# one stroke period; /dynamic pp -> ff during a roll makes the strokes grow
# to the single ff stroke's force; /status reports the roll; /hit during a
# roll, /hit R roll, and a roll on a drum out of reach, on a drum being
# retuned or with unknown words are refused with /error.
# Onsets are the /impact arrival times at the client (the loopback adds a
# jitter well below a millisecond, against strokes 80-170 ms apart).
# Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."

DAEMON=${TIMPANISTD:-server/timpanistd}
OUT=tests/out/daemon-roll
mkdir -p "$OUT"
failures=0
DPID=""
trap '[ -n "$DPID" ] && kill -TERM "$DPID" 2>/dev/null' EXIT

. tests/integration/lib.bash

use_python_osc
value() { awk -v key="$1" '$1 == key {print $2; exit}' "$2"; }
within() { awk -v v="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(v != "" && v >= lo && v <= hi) }'; }

: >"$OUT/serve.log"
timeout -s KILL 300 "$DAEMON" serve --port 0 --data data 2>"$OUT/serve.log" &
DPID=$!
PORT=$(listening_port "$OUT/serve.log" "$DPID")
check "the daemon starts" test -n "$PORT"
[ -n "$PORT" ] || exit 1

"$PYTHON" - "$PORT" >"$OUT/roll.txt" <<'EOF'
import sys, time, statistics
import tposc
client = tposc.Client(int(sys.argv[1]))

def subscribe():
    client.send("/subscribe", client.port)  # renews the 10 s lease

def impacts(got):
    return [(t, args) for t, address, args in got if address == "/impact"]

def cv(values):
    return statistics.pstdev(values) / statistics.mean(values) if len(values) > 2 else -1

def first(got, address):
    return next(((t, args) for t, a, args in got if a == address), (None, None))

subscribe()
client.status()
client.collect(0.3)

# the single-stroke ff level: three legato ff hits
client.send("/dynamic", "ff")
single_ff = []
for hand in "RLR":
    subscribe()
    client.send("/hit", hand)
    single_ff += [args[6] for _, args in impacts(client.collect(1.2))]
print("single_ff", statistics.mean(single_ff) if single_ff else -1)
client.send("/dynamic", "mf")
client.collect(0.5)

# a 2 s roll at mf, started with a float as Pd sends it
subscribe()
start = time.monotonic()
client.send("/roll", 1.0)
got = client.collect(1.0)
status = client.status(2.0)
got += client.collect(1.0)
client.send("/hit", "R")
got += client.collect(0.05)
stop = time.monotonic()
client.send("/roll", 0)
after = client.collect(1.2)
_, planned = first(got, "/roll/planned")
print("planned_in_ms", planned[1] if planned else -1)
print("rate_hz", planned[2] if planned else -1)
print("status_rolling", status["rolling"])
print("status_roll_dynamic", status["roll_dynamic"])
_, refused = first(got, "/error")
print("hit_refused", 1 if refused and "/roll 0" in refused[0] else 0)
strokes = impacts(got)
onsets = [t for t, _ in strokes]
print("strokes", len(strokes))
print("first_impact_ms", (onsets[0] - start) * 1e3 if onsets else -1)
steady = strokes[1:]  # the first starts from rest
intervals = [b - a for a, b in zip(onsets[1:], onsets[2:])]
print("onset_cv", cv(intervals))
print("period_ms", statistics.mean(intervals) * 1e3 if intervals else -1)
print("force_cv", cv([args[6] for _, args in steady]))
print("force_mean", statistics.mean(args[6] for _, args in steady) if steady else -1)
hands = "".join(args[0][0] for _, args in strokes)
print("alternating", 1 if hands and all(a != b for a, b in zip(hands, hands[1:])) else 0)
buzz = [t for t, a, args in got if a == "/rebound"
        and any(0 <= t - o < 0.030 for o, s in strokes if s[0] == args[0])]
print("buzz", len(buzz))
ended_t, ended = first(after, "/roll/ended")
print("ended_strokes", ended[0] if ended else -1)
print("ended_last_in_ms", ended[1] if ended else -1)
late = [t for t, _ in impacts(after)]
print("after_stop", len(late))
print("stop_latency_ms", (max(late) - stop) * 1e3 if late else 0)
print("after_stop_rolling", client.status()["rolling"])

# pp -> ff during a roll
subscribe()
client.send("/dynamic", "pp")
client.send("/roll", 1)
soft = client.collect(1.0)
client.send("/dynamic", "ff")
swell = client.collect(1.8)
client.send("/roll", 0)
client.collect(0.6)
soft_forces = [args[6] for _, args in impacts(soft)]
forces = [args[6] for _, args in impacts(swell)]
print("pp_force", statistics.mean(soft_forces[1:]) if len(soft_forces) > 1 else -1)
print("swell_forces", ",".join("%.1f" % f for f in forces))
print("roll_ff_max", max(forces) if forces else -1)
print("swell_last", forces[-1] if forces else -1)

# the first stroke from the ready stance (printed: a timing, not a check)
client.send("/live/ready", 1)
client.collect(1.0)
subscribe()
start = time.monotonic()
client.send("/roll", 1)
got = client.collect(0.6)
client.send("/roll", 0)
client.collect(0.6)
client.send("/live/ready", 0)
client.collect(1.0)
stance = [t for t, _ in impacts(got)]
print("stance_first_impact_ms", (stance[0] - start) * 1e3 if stance else -1)

# a second /roll 1 changes the roll (its dynamic)
subscribe()
client.send("/roll", 1, "one_third", "p")
client.collect(0.4)
client.send("/roll", 1, "one_third", "f")
changed = client.collect(0.5)
status = client.status()
client.send("/roll", 0)
client.collect(0.6)
print("change_replied", 1 if first(changed, "/roll/planned")[1] else 0)
print("changed_dynamic", status["roll_dynamic"])
print("watchdog_resets", client.status()["watchdog_resets"])

# refusals
def refusal(*message):
    client.send(*message)
    got = client.collect(0.4)
    _, error = first(got, "/error")
    if first(got, "/roll/planned")[1]:
        client.send("/roll", 0)
        client.collect(0.5)
    return error[0] if error else ""

print("err_dynamic", refusal("/roll", 1, "one_third", "loud"))
print("err_location", refusal("/roll", 1, "edge"))
print("err_pitch", refusal("/roll", 1, "one_third", "mf", "E2"))
print("err_switch", refusal("/roll", 2))
print("err_hit_roll", refusal("/hit", "R", "roll"))
client.send("/drums", "29:F2 26:A2 23:D3")
client.collect(0.5)
# a roll on the drum on the player's side: the torso turns to it, and every
# stroke is on it
client.send("/roll", 1, "one_third", "mf", "F2")
side = client.collect(1.5)
client.send("/roll", 0)
side += client.collect(0.8)
print("side_drums", *sorted(set(int(args[8]) for t, a, args in side if a == "/impact")))
print("side_strokes", sum(1 for t, a, args in side if a == "/impact"))
client.send("/tune", 2, "C3")
print("err_pedal", refusal("/roll", 1, "one_third", "mf", "@2"))
client.send("/unsubscribe", client.port)
EOF
R=$OUT/roll.txt
sed 's/^/# /' "$R"
check "/roll 1.0 replies /roll/planned with a roll rate of 6..12 strokes/s ($(value rate_hz "$R"))" \
    within "$(value rate_hz "$R")" 6 12
check "/status says rolling 1 and the roll's dynamic mf during it" \
    test "$(value status_rolling "$R") $(value status_roll_dynamic "$R")" = "1 mf"
check "a 2 s roll plays about 2 s of strokes ($(value strokes "$R"))" \
    awk -v n="$(value strokes "$R")" -v r="$(value rate_hz "$R")" 'BEGIN { exit !(n >= 2 * r - 4 && n <= 2 * r + 2) }'
check "their period is the rate's ($(value period_ms "$R") ms)" \
    awk -v p="$(value period_ms "$R")" -v r="$(value rate_hz "$R")" 'BEGIN { d = p * r / 1000 - 1; exit !(d < 0.05 && d > -0.05) }'
check "onsets evenly spaced: inter-onset CV <= 8 % ($(value onset_cv "$R"))" \
    within "$(value onset_cv "$R")" 0 0.08
check "forces even: CV <= 8 % ($(value force_cv "$R"))" within "$(value force_cv "$R")" 0 0.08
check "the hands alternate" test "$(value alternating "$R")" = 1
check "no second contact within 30 ms of a stroke ($(value buzz "$R"))" test "$(value buzz "$R")" = 0
check "/hit during a roll is refused, pointing to /roll 0" test "$(value hit_refused "$R")" = 1
check "/roll 0 replies /roll/ended with the roll's strokes ($(value ended_strokes "$R"))" \
    awk -v e="$(value ended_strokes "$R")" -v n="$(value strokes "$R")" 'BEGIN { exit !(e >= n && e <= n + 1) }'
check "after /roll 0 at most the stroke in flight lands ($(value after_stop "$R"))" \
    within "$(value after_stop "$R")" 0 1
check "planned to land within one stroke period of it ($(value ended_last_in_ms "$R") ms; measured $(value stop_latency_ms "$R") ms)" \
    awk -v l="$(value ended_last_in_ms "$R")" -v r="$(value rate_hz "$R")" 'BEGIN { exit !(l >= 0 && l <= 1000 / r) }'
check "/status says rolling 0 after it" test "$(value after_stop_rolling "$R")" = 0
check "/dynamic pp -> ff swells the roll to the single ff stroke's force less 5 % ($(value roll_ff_max "$R") N, single $(value single_ff "$R") N)" \
    awk -v m="$(value roll_ff_max "$R")" -v s="$(value single_ff "$R")" 'BEGIN { exit !(s > 0 && m >= 0.95 * s) }'
# monotonic: no stroke softer than the one before by more than 6 % of the
# single ff force (the spread of a steady roll's forces is about 2 %)
check "and the force grows monotonically from the pp roll's ($(value pp_force "$R") N), within 6 % of ff" \
    awk -v list="$(value swell_forces "$R")" -v s="$(value single_ff "$R")" -v p="$(value pp_force "$R")" 'BEGIN {
        n = split(list, f, ","); if (n < 8 || !(f[n] > 3 * p)) exit 1
        for (i = 2; i <= n; i++) if (f[i] < f[i - 1] - 0.06 * s) exit 1
        exit 0 }'
check "a second /roll 1 changes the roll's dynamic (to $(value changed_dynamic "$R"))" \
    test "$(value change_replied "$R") $(value changed_dynamic "$R")" = "1 f"
check "no watchdog reset" test "$(value watchdog_resets "$R")" = 0
refused() { grep -q "^$1 .*$2" "$R"; }
check "an unknown dynamic is refused" refused err_dynamic "unknown dynamic 'loud'"
check "an unknown location is refused" refused err_location "unknown location 'edge'"
check "a pitch no drum is tuned to is refused" refused err_pitch "no drum is tuned to E2"
check "a switch other than 0 or 1 is refused" refused err_switch "expected 0 or 1"
check "/hit R roll is refused, pointing to /roll" refused err_hit_roll "/roll 1 starts one"
check "a roll on the set's drum 1 (F2) plays every stroke on it ($(value side_strokes "$R") strokes)" \
    bash -c "[ '$(value side_drums "$R")' = 1 ] && [ '$(value side_strokes "$R")' -ge 8 ]"
check "a roll on a drum whose pedal moves is refused" refused err_pedal "being retuned"
exit $((failures > 0))
