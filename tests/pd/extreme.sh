#!/usr/bin/env bash
# Pd tests of [membrane~], [strike~] and [sampler~] under extreme input, in
# `pd -batch -nrt -nosound`:
#   - every float message and every strike field gets NaN (from [expr]), +inf,
#     -inf, huge, tiny, zero and negative values, then arguments of the wrong
#     type or number (extreme-messages-*.pd); [sampler~] also opens a missing
#     path, an empty, a non-audio, a NaN-holding, a huge-valued file, a FIFO,
#     a directory with no sound and one with bad files among good ones;
#   - 10 000 strikes of 10 kN per block for 2 s (extreme-flood.pd), timed in
#     the same run against one strike per block and against Pd passing the
#     same messages to a vanilla object;
#   - many instances at once, mode counts and models changing while struck,
#     DSP off and on while ringing, up- and downsampled subpatches
#     (extreme-instances.pd).
# Checks: Pd exits cleanly, the output is finite, sounding and under the
# stated ceiling, every bad input printed an error naming the object and what
# was expected, and a flooded block costs a bounded factor of Pd's own
# passing of the same messages. Prints "ok NAME" / "not ok NAME" per check; exits 1 if any
# failed.
set -u
cd "$(dirname "$0")/../.."
out=tests/out/extreme
rm -rf "$out"
mkdir -p "$out"
failures=0

check() { # check NAME CONDITION-STATUS
    if [ "$2" -eq 0 ]; then echo "ok $1"; else echo "not ok $1"; failures=$((failures + 1)); fi
}

run_pd() { # run_pd LOG ARGS... : Pd headless at 48 kHz with our externals and test patches
    local log=$1
    shift
    timeout 60 pd -batch -nrt -nosound -noprefs -r 48000 -stderr -path pd-externals \
        -path tests/pd "$@" >"$log" 2>&1
}

peak_of() { # peak_of LOG : the peak check-recording printed, or 1e99 when none
    local peak
    peak=$(grep -m1 '^peak:' "$1" | awk '{ print $2 }')
    echo "${peak:-1e99}"
}

# recorded_ok LOG STATUS CEILING: Pd quit 0 (check-recording: finite and
# louder than 0.001), printed "finite: 1", and the peak is under CEILING
recorded_ok() {
    [ "$2" -eq 0 ] && grep -q '^finite: 1$' "$1" &&
        awk -v p="$(peak_of "$1")" -v c="$3" 'BEGIN { exit !(p < c) }'
}

# Stated ceilings of the output (synth/*.h): a membrane mode never exceeds
# TPS_MEMBRANE_MODE_CEILING (1000), a signal drum partial
# TPS_SIGNAL_PARTIAL_CEILING (1000, 8 partials); a sampler plays 16 voices
# and 16 fading ones, each at most at the level law's peak for its strike
# (tps_common.h: 2.55 for 10 kN at 50 m/s, the largest strike).
declare -A ceiling=([membrane]=$((1000 * 4096)) [strike]=8000 [sampler]=82)
declare -A flood_ceiling=([membrane]=$((1000 * 256)) [strike]=8000 [sampler]=82)

# ---- bad sample files for [sampler~] ---------------------------------------
le32() { printf '\\x%02x\\x%02x\\x%02x\\x%02x' $(($1 & 255)) $((($1 >> 8) & 255)) \
    $((($1 >> 16) & 255)) $((($1 >> 24) & 255)); }
float_wav() { # float_wav FILE SAMPLE-BYTES... : 48 kHz mono 32-bit float WAV
    local file=$1 data=$((4 * ($# - 1)))
    shift
    {
        printf 'RIFF'; printf "$(le32 $((36 + data)))"; printf 'WAVEfmt '; printf "$(le32 16)"
        printf '\x03\x00\x01\x00'; printf "$(le32 48000)"; printf "$(le32 192000)"
        printf '\x04\x00\x20\x00data'; printf "$(le32 "$data")"
        for sample in "$@"; do printf "$sample"; done
    } >"$file"
}
quarter='\x00\x00\x80\x3e'
: >"$out/empty.wav"
echo "not a sound file" >"$out/junk.wav"
float_wav "$out/nan.wav" "$quarter" "$quarter" '\x00\x00\xc0\x7f' "$quarter" # 0.25 0.25 NaN
float_wav "$out/huge.wav" "$quarter" '\xca\xf2\x49\x71'                     # 0.25 1e+30
mkfifo "$out/fifo.wav"
mkdir -p "$out/no-sound" "$out/mixed"
echo "no sound here" >"$out/no-sound/notes.txt"
cp data/samples/timpani-p45-v090.flac "$out/junk.wav" "$out/nan.wav" "$out/mixed/"

# ---- extreme messages --------------------------------------------------------
declare -A float_messages=(
    [membrane]="radius tension density mass modes resonance contact pitch"
    [strike]="pitch decay brightness contact"
    [sampler]="pitch note contact")
strike_forms=("V V V V" "V 0.3 4 50" "0.5 V 4 50" "0.5 0.3 V 50" "0.5 0.3 4 V")
declare -A value_patterns=([NaN]='-?nan' [+inf]='inf' [-inf]='-inf')

# reported LOG OBJECT MESSAGE VALUE-PATTERN: an error of OBJECT~ names the
# message and the value it received
reported() {
    grep -E "^error: $2~[ :]" "$1" | grep -E "(^|[ :])$3[ :]" |
        grep -qE "(^| )$4( |:|$)"
}

declare -A wrong_expected
wrong_expected[membrane]="radius expects a float, the head's radius in m .*: got 'foo'
radius expects .*: got nothing
radius expects .*: got 2 arguments
tension expects .*: got 'foo'
density expects .*: got nothing
mass expects .*: got 2 arguments
modes expects .*: got 'foo'
resonance expects .*: got nothing
model expects ideal or timpani: got 3
model expects ideal or timpani: got 0 arguments
model expects ideal or timpani: got 2 arguments
unknown model 'kettle': expected ideal or timpani
clear takes no arguments: got 1
pitch expects a float, the pitch heard in Hz .*: got 'foo'"
wrong_expected[strike]="pitch expects a float, the principal partial in Hz .*: got 'foo'
pitch expects .*: got nothing
pitch expects .*: got 2 arguments
decay expects .*: got 'foo'
brightness expects .*: got 2 arguments"
wrong_expected[sampler]="pitch expects a float, the pitch in Hz .*: got 'foo'
pitch expects .*: got nothing
pitch expects .*: got 2 arguments
note expects a float, a MIDI note .*: got 'foo'
open expects one symbol, the PATH .*: got 0 arguments
open expects one symbol, the PATH .*: got 3
open expects one symbol, the PATH .*: got 2 arguments
.*extreme/missing: error: no such file or directory
.*extreme/empty.wav: error: cannot read as a sound file
.*extreme/junk.wav: error: cannot read as a sound file
.*extreme/nan.wav: error: sample 2 is -?nan: expected finite samples
.*extreme/huge.wav: error: sample 1 is 1e\+30: expected finite samples
.*extreme/fifo.wav: error: expected a directory of samples or a sound file
.*extreme/no-sound: error: no sound files
2 file\(s\) of .*extreme/mixed skipped, the first: .*junk.wav"
common_expected="contact expects a float, 0 \(from the velocity\) or .*: got nothing
contact expects .*: got 'x'
contact expects .*: got 2 arguments
no method for 'float'
no method for 'bang'
no method for 'symbol'
no method for 'foo'"

for object in membrane strike sampler; do
    log=$out/messages-$object.log
    run_pd "$log" -open "tests/pd/extreme-messages-$object.pd"
    status=$?
    recorded_ok "$log" "$status" "${ceiling[$object]}"
    check "[$object~] takes NaN, inf, huge, tiny and wrong messages and still sounds, finite, peak $(peak_of "$log") < ${ceiling[$object]}" $?

    missing=""
    for value in NaN +inf -inf; do
        pattern=${value_patterns[$value]}
        for message in ${float_messages[$object]}; do
            reported "$log" "$object" "$message" "$pattern" || missing="$missing $message=$value"
        done
        for form in "${strike_forms[@]}"; do
            fields=${form//V/$pattern}
            grep -qE "^error: $object~: strike ${fields//./\\.} out of range" "$log" ||
                missing="$missing 'strike $form'=$value"
        done
    done
    [ -z "$missing" ]
    check "[$object~] reports NaN, +inf and -inf in every float message and strike field${missing:+ (missing:$missing)}" $?

    missing=""
    while IFS= read -r expected; do
        grep -qE "^error: $object~: $expected" "$log" || missing="$missing [$expected]"
    done <<<"${wrong_expected[$object]}
$common_expected"
    [ "$(grep -cE "^error: $object~: strike expects R THETA VELOCITY FORCE" "$log")" -ge 3 ] ||
        missing="$missing [strike with 0, 2 and a symbol argument]"
    [ -z "$missing" ]
    check "[$object~] reports wrong types, missing and extra arguments saying what was expected${missing:+ (missing:$missing)}" $?
done

# ---- floods ------------------------------------------------------------------
# phases of extreme-flood.pd, in blocks of 64 samples at 48 kHz
declare -A phase_blocks=([idle]=375 [normal]=375 [dispatch]=375 [flood]=1500)
per_block_us() { # per_block_us LOG PHASE : wall time per block of the phase, us
    grep -m1 "^$2-ms:" "$1" | awk -v blocks="${phase_blocks[$2]}" '{ printf "%.2f", $2 * 1000 / blocks }'
}

for object in membrane strike sampler; do
    patch=$out/flood-$object.pd
    printf '#N canvas 0 0 400 200 12;\n#X obj 20 20 extreme-flood %s~ pd-extreme-flood-%s;\n' \
        "$object" "$object" >"$patch"
    log=$out/flood-$object.log
    run_pd "$log" -open "$patch"
    status=$?
    recorded_ok "$log" "$status" "${flood_ceiling[$object]}"
    check "[$object~] under 10 000 strikes of 10 kN per block for 2 s: finite, sounding, peak $(peak_of "$log") < ${flood_ceiling[$object]}" $?
    idle=$(per_block_us "$log" idle)
    normal=$(per_block_us "$log" normal)
    dispatch=$(per_block_us "$log" dispatch)
    flood=$(per_block_us "$log" flood)
    figures="us/block: idle ${idle:-?}, 1 strike ${normal:-?}, 10 000 messages to [route] ${dispatch:-?}, 10 000 strikes ${flood:-?}"
    ratios=$(awk -v n="${normal:-0}" -v d="${dispatch:-0}" -v f="${flood:-0}" 'BEGIN {
        if (d > 0 && n > 0) printf "flood/dispatch %.2f, flood/normal %.0f", f / d, f / n }')
    # strikes coalesce, so a flooded block costs a few times what Pd spends
    # passing the messages on (1.3-2.7 measured on a loaded machine), not
    # 10 000 strikes' synthesis (100x and more)
    awk -v d="${dispatch:-0}" -v f="${flood:-0}" 'BEGIN { exit !(d > 0 && f > 0 && f < 6 * d) }'
    check "[$object~] a flooded block costs under 6x Pd's own passing of its messages ($figures; ${ratios:-no figures})" $?
done

# ---- many instances, DSP off and on, extreme rates ------------------------------
log=$out/instances.log
run_pd "$log" -open tests/pd/extreme-instances.pd
status=$?
# 6 membranes of up to 4096 modes, 5 signal drums, 4 samplers
instances_ceiling=$((6 * ${ceiling[membrane]} + 5 * ${ceiling[strike]} + 4 * ${ceiling[sampler]}))
recorded_ok "$log" "$status" "$instances_ceiling"
check "12 instances struck while modes, models and sets change, DSP off and on: finite, sounding (peak $(peak_of "$log"))" $?
missing=""
for object in membrane strike sampler; do
    for rate in '1\.536e\+06 Hz: expected 1000\.\.768000 Hz, running at 768000' \
        '750 Hz: expected 1000\.\.768000 Hz, running at 1000'; do
        grep -qE "^error: $object~: sample rate $rate" "$log" || missing="$missing $object~@${rate%% *}"
    done
done
[ -z "$missing" ]
check "each object reports an up- or downsampled rate outside 1..768 kHz and the rate it runs at${missing:+ (missing:$missing)}" $?
! grep -vE "^error: (membrane|strike|sampler)~: sample rate |^(peak|finite):|biggest amplitude" "$log" | grep -q .
check "nothing else is printed while 12 instances are struck and changed" $?

[ "$failures" -eq 0 ]
