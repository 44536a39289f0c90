#!/usr/bin/env bash
# bench-live-roll.sh — the live roll (/roll) over the loopback, as
# tests/integration/daemon-roll.sh plays it: the roll rate, the evenness of a
# 2 s roll at mf (inter-onset and force CV), the latency from /roll 1 to the
# first impact (from the ready pose and from the ready stance), from /roll 0
# to the last impact, and the force span of a pp -> ff swell against a single
# legato ff stroke. Figures only: the checks are the test's.
set -u
cd "$(dirname "$0")/../.."
if ! bash tests/integration/daemon-roll.sh >tests/out/bench-live-roll.log 2>&1 &&
    grep -q '^skip' tests/out/bench-live-roll.log; then
    sed -n 's/^skip/skip/p' tests/out/bench-live-roll.log
    exit 0
fi
R=tests/out/daemon-roll/roll.txt
[ -s "$R" ] || { echo "skip the roll was not measured (tests/out/bench-live-roll.log)"; exit 0; }
awk '
    { v[$1] = $2 }
    END {
        printf "live roll: %.2f strokes/s; 2 s at mf: inter-onset CV %.2f %%, force CV %.2f %% (mean %.1f N)\n",
            v["rate_hz"], 100 * v["onset_cv"], 100 * v["force_cv"], v["force_mean"]
        printf "live roll: /roll 1 -> first impact %.0f ms (planned %.0f ms), from the ready stance %.0f ms; /roll 0 -> last impact %.0f ms (planned %.0f ms), %d stroke(s) after it\n",
            v["first_impact_ms"], v["planned_in_ms"], v["stance_first_impact_ms"], v["stop_latency_ms"], v["ended_last_in_ms"], v["after_stop"]
        printf "live roll: /dynamic pp -> ff: %.1f N -> %.1f N (single legato ff %.1f N: %.1f %%)\n",
            v["pp_force"], v["roll_ff_max"], v["single_ff"], 100 * v["roll_ff_max"] / v["single_ff"]
    }' "$R"
