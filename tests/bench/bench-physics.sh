#!/usr/bin/env bash
# Benchmark of the physics engine (server/simulation.h) on the 240-note
# two-hand score data/scores/bench-240.score: real-time factor, microseconds
# per physics step, and the share inside ODE versus our code. The program is
# tests/bench/physics/bench_physics.c; BENCH_SCORE and BENCH_REPEATS override
# the score and the number of runs (the best is reported). Figures only.
set -u
cd "$(dirname "$0")/../.."
out=tests/out/bench-physics
mkdir -p "$out"
score=${BENCH_SCORE:-data/scores/bench-240.score}
repeats=${BENCH_REPEATS:-3}

cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -Iserver tests/bench/physics/bench_physics.c \
    server/libtimpanist.a -lode -lm -o "$out/bench_physics" || exit 1
"$out/bench_physics" data/gestures "$score" "$repeats"
