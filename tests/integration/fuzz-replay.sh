#!/usr/bin/env bash
# The fuzzing targets' inputs without libFuzzer: builds the replay binaries
# (make fuzz-replay: the harnesses of tests/fuzz/ built with the normal
# compiler, and again with the fuzzers' ASan+UBSan objects) and runs every
# seed (tests/fuzz/corpus/TARGET, and the shipped scores and gesture units)
# and every regression input (tests/fuzz/regressions/TARGET, what fuzzing
# once found) through each target in both builds. A target passes when every
# input ran to its end: no crash, no broken property (an abort), no
# sanitizer report. Prints "ok NAME" / "not ok NAME" per target and build.
set -u
cd "$(dirname "$0")/../.."

OUT=tests/out/fuzz-replay
mkdir -p "$OUT"
failures=0

check() {
    local name=$1
    shift
    if "$@"; then echo "ok $name"; else echo "not ok $name"; failures=$((failures + 1)); fi
}

if ! make -s --no-print-directory fuzz-replay >"$OUT/build.log" 2>&1; then
    cat "$OUT/build.log" >&2
    echo "not ok the fuzzing harnesses build as replay binaries"
    exit 1
fi

# replay BINARY DIR...: every input of the directories through the binary
# (a target's regressions/ directory exists once fuzzing found something).
replay() {
    local binary=$1 log=$OUT/$1.log dirs=() dir
    shift
    for dir in "$@"; do [ -d "$dir" ] && dirs+=("$dir"); done
    ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} build/fuzz/"$binary" "${dirs[@]}" >"$log" 2>&1 ||
        { tail -n 8 "$log" >&2; return 1; }
    ! grep -qE 'runtime error:|ERROR: (Address|Leak)Sanitizer' "$log" &&
        grep -q '^replayed [1-9]' "$log"
}

for build in replay replay-san; do
    [ "$build" = replay ] && how="" || how=" (ASan+UBSan)"
    check "every OSC seed and regression datagram goes through liblo's dispatch and the daemon's OSC thread$how" \
        replay "$build-osc" tests/fuzz/corpus/osc tests/fuzz/regressions/osc
    check "every score seed, shipped score and regression input parses or is refused, and plans$how" \
        replay "$build-score" tests/fuzz/corpus/score tests/fuzz/regressions/score data/scores tests/scores
    check "every BVH seed, shipped gesture unit and regression input reads or is refused$how" \
        replay "$build-bvh" tests/fuzz/corpus/bvh tests/fuzz/regressions/bvh data/gestures
done

[ "$failures" -eq 0 ]
