#!/usr/bin/env bash
# Pd tests of [membrane~], [strike~] and [sampler~] (pd-externals/): each
# external is loaded in `pd -batch -nrt -nosound`, struck, recorded with
# tabwrite~ and written with soundfiler (check-recording.pd, into tests/out/),
# and its output must be finite and non-silent; bad input must print errors
# and leave it sounding; every help patch must open with no error.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
mkdir -p tests/out
failures=0

check() { # check NAME CONDITION-STATUS
    if [ "$2" -eq 0 ]; then echo "ok $1"; else echo "not ok $1"; failures=$((failures + 1)); fi
}

run_pd() { # run_pd LOG ARGS... : Pd headless (48 kHz unless RATE_HZ) with our externals
    local log=$1
    shift
    timeout 60 pd -batch -nrt -nosound -noprefs -r "${RATE_HZ:-48000}" -stderr -path pd-externals \
        "$@" >"$log" 2>&1
}

# A recording passed when Pd quit 0 (check-recording's verdict), printed
# "finite: 1", and the peak is above the threshold.
recording_ok() { # recording_ok LOG STATUS
    [ "$2" -eq 0 ] && grep -q '^finite: 1$' "$1" && grep -qE '^peak: [0-9.]+' "$1"
}

for object in membrane strike sampler; do
    log=tests/out/pd-play-$object.log
    run_pd "$log" -open "tests/pd/play-$object.pd"
    status=$?
    recording_ok "$log" "$status"
    check "[$object~] loads, sounds when struck and stays finite ($(grep -m1 '^peak:' "$log"))" $?
    ! grep -qiE "couldn't create|error" "$log"
    check "[$object~] plays two strikes with no error in the Pd window" $?
done

# at 44.1 kHz: the membrane and the drum recompute, the 48 kHz samples are resampled
for object in membrane strike sampler; do
    log=tests/out/pd-play-$object-44k.log
    RATE_HZ=44100 run_pd "$log" -open "tests/pd/play-$object.pd"
    status=$?
    recording_ok "$log" "$status" && ! grep -qiE "couldn't create|error" "$log"
    check "[$object~] sounds at 44.1 kHz too ($(grep -m1 '^peak:' "$log"))" $?
done

echo junk >tests/out/junk.wav # an unreadable "sound file" for [sampler~]
declare -A expected_errors=(
    [membrane]="radius modes model tension density resonance contact pitch strike"
    [strike]="pitch decay brightness contact strike"
    [sampler]="no such file|cannot read pitch note strike")
for object in membrane strike sampler; do
    log=tests/out/pd-bad-$object.log
    run_pd "$log" -open "tests/pd/bad-input-$object.pd"
    status=$?
    recording_ok "$log" "$status"
    check "[$object~] still sounds, finite, after bad input ($(grep -m1 '^peak:' "$log"))" $?
    missing=""
    for word in ${expected_errors[$object]}; do
        grep -qE "^error: $object~.*($word)" "$log" || missing="$missing $word"
    done
    [ -z "$missing" ]
    check "[$object~] reports each bad input with an error${missing:+ (missing:$missing)}" $?
done

for help in pd-externals/*-help.pd pd-externals/timpanist-meta.pd; do
    log=tests/out/pd-$(basename "$help" .pd).log
    run_pd "$log" -open "$help" -send "pd quit"
    status=$?
    [ "$status" -eq 0 ] && ! grep -qiE "couldn't create|error" "$log"
    check "$(basename "$help") opens with no error" $?
done

[ "$failures" -eq 0 ]
