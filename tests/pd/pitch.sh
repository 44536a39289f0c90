#!/usr/bin/env bash
# pitch.sh — the pitch heard from the Pd externals themselves: each is tuned
# and struck four times in `pd -batch` (tests/pd/pitch-externals.pd):
# [membrane~] with `pitch` on four head sizes (32, 26, 23 and 20 inches, the
# last in the ideal model), [strike~] with `pitch`, [sampler~] with `pitch`
# and `note`, at D2, A2, D3 and A3; build/bin/audio_partial measures the
# strongest partial near each pitch in the recordings. The membrane and the
# signal drum must ring at the pitch within 1 cent, the sampler (recordings
# resampled from their measured pitch) within 1 % (17 cents).
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
mkdir -p tests/out
log=tests/out/pd-pitch.log
rm -f tests/out/pd-pitch-*.wav
timeout 60 "$PD" -batch -nrt -nosound -noprefs -r 48000 -stderr -path pd-externals \
    -open tests/pd/pitch-externals.pd >"$log" 2>&1
pd_status=$?

failed=0
check "the test patch tunes and strikes the three externals with no error" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -qE \"couldn't create|^error|warning\" '$log'"
names=(D2 A2 D3 A3)
pitches=(73.42 110 146.83 220)
for object in membrane strike sampler; do
    wav=tests/out/pd-pitch-$object.wav
    mapfile -t heard < <(build/bin/audio_partial "$wav" 0 0 73.42 2.2 110 4.4 146.83 6.6 220 2>/dev/null)
    limit=1
    [ "$object" = sampler ] && limit=17.2
    for k in 0 1 2 3; do
        read -r hz cents _ <<<"${heard[$k]:-none}"
        check "[$object~] at ${names[$k]} (${pitches[$k]} Hz) rings at ${hz:-none} Hz, ${cents:-?} cents off (within $limit)" \
            awk -v c="${cents:-x}" -v l="$limit" 'BEGIN { exit !(c == c + 0 && c <= l && c >= -l) }'
    done
done
exit "$failed"
