#!/usr/bin/env bash
# Benchmark of the physics engine (server/simulation.h) on the 240-note
# two-hand score data/scores/bench-240.score: real-time factor, microseconds
# per physics step, and the share inside ODE versus our code (the program
# tests/bench/physics/bench_physics.c), then the offline render of the same
# score with the events, trajectory and motion files written (timpanistd
# render). BENCH_SCORE and BENCH_REPEATS override the score and the number of
# runs (the best is reported). Figures only, never pass/fail.
set -u
cd "$(dirname "$0")/../.."
out=tests/out/bench-physics
mkdir -p "$out"
score=${BENCH_SCORE:-data/scores/bench-240.score}
repeats=${BENCH_REPEATS:-3}

cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -Iserver tests/bench/physics/bench_physics.c \
    server/libtimpanist.a -lode -lm -o "$out/bench_physics" || exit 1
"$out/bench_physics" data/gestures "$score" "$repeats"

# the whole offline render, files written: best wall time of the repeats
simulated=$("$out/bench_physics" data/gestures "$score" 1 | awk '/simulated/ { print $(NF-4) }')
best=""
for _ in $(seq "$repeats"); do
    start=$(date +%s.%N)
    server/timpanistd render "$score" --events "$out/events.csv" \
        --trajectory "$out/trajectory.csv" --motion "$out/motion.bvh" >/dev/null || exit 1
    end=$(date +%s.%N)
    best=$(awk -v s="$start" -v e="$end" -v b="$best" 'BEGIN { t = e - s;
           if (b == "" || t < b) print t; else print b }')
done
awk -v t="$best" -v sim="$simulated" 'BEGIN {
    printf "timpanistd render (events, trajectory, motion): %.2f s for %.1f s: %.0f x real time\n",
           t, sim, sim / t }'
