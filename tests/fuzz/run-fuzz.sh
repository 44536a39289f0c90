#!/usr/bin/env bash
# run-fuzz.sh TARGET... — `make fuzz`: runs each libFuzzer target of
# build/fuzz/ in turn for FUZZ_SECONDS seconds or FUZZ_RUNS executions,
# whichever ends first (60 seconds when neither is set), from its seeds (tests/fuzz/corpus/TARGET), its regression inputs
# (tests/fuzz/regressions/TARGET) and what earlier runs found
# (build/fuzz/corpus/TARGET, where new inputs go), with its dictionary
# (tests/fuzz/TARGET.dict); the score and BVH targets also read the shipped
# scores and gesture units. A crash, leak, sanitizer report or timeout is
# written to tests/fuzz/crashes/TARGET-*. Prints each target's final
# statistics; exits 1 when any target failed.
set -u
cd "$(dirname "$0")/../.."

FUZZ_SECONDS=${FUZZ_SECONDS:-}
FUZZ_RUNS=${FUZZ_RUNS:-}
[ -n "$FUZZ_SECONDS$FUZZ_RUNS" ] || FUZZ_SECONDS=60
mkdir -p tests/fuzz/crashes

# The longest input each target is given, bytes: an OSC datagram a little
# past the daemon's 40 000-byte message bound; a score of a hundred or so
# notes (their planning is most of the target's time); a BVH hierarchy with some
# frames (the shipped units, 54 KB, are cut to it as seeds).
max_len() {
    case $1 in
    osc) echo 45000 ;;
    score) echo 2048 ;;
    bvh) echo 8192 ;;
    *) echo 4096 ;;
    esac
}

# The project's own files, read as further seeds (never written to).
extra_seeds() {
    case $1 in
    score) echo data/scores tests/scores ;;
    bvh) echo data/gestures ;;
    esac
}

failed=()
for target in "$@"; do
    work=build/fuzz/corpus/$target
    mkdir -p "$work" "tests/fuzz/regressions/$target"
    budget=()
    [ -z "$FUZZ_RUNS" ] || budget+=(-runs="$FUZZ_RUNS")
    [ -z "$FUZZ_SECONDS" ] || budget+=(-max_total_time="$FUZZ_SECONDS")
    echo "fuzz $target: ${budget[*]} -max_len=$(max_len "$target")"
    log=build/fuzz/$target.log
    nice -n 10 "build/fuzz/fuzz-$target" "${budget[@]}" -max_len="$(max_len "$target")" \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -dict="tests/fuzz/$target.dict" -artifact_prefix="tests/fuzz/crashes/$target-" \
        "$work" "tests/fuzz/corpus/$target" "tests/fuzz/regressions/$target" \
        $(extra_seeds "$target") >"$log" 2>&1
    status=$?
    grep -E '^#[0-9]+.*(DONE|pulse|INITED)|^stat::|^==[0-9]+==ERROR|^SUMMARY|deadly signal|Test unit written' "$log" |
        tail -n 12
    if [ "$status" -ne 0 ]; then
        tail -n 30 "$log"
        echo "fuzz $target: FAILED (status $status), see $log and tests/fuzz/crashes/"
        failed+=("$target")
    else
        echo "fuzz $target: no crash"
    fi
done
if [ "${#failed[@]}" -gt 0 ]; then
    echo "fuzz: crashes in ${failed[*]}"
    exit 1
fi
