#!/usr/bin/env bash
# drums-audio.sh — the pitch heard in `timpanistd render --audio` for a set of
# drums: a score on the standard four (32, 29, 26, 23 inches at D2, F2, A2,
# D3, american setup: the low drum on the player's left) with a pedal change
# of drum 2, rendered with each sound; build/bin/audio_partial measures the
# strongest partial near each primary impact's pitch_hz (the events CSV's
# column) in the second after its onset. Checks: the file is stereo (a set of
# several drums); every note's (1,1) partial within 1 % (17.2 cents) of its
# scored pitch, for every drum and every sound (the cents printed); the low
# drum, on the player's left, louder on the audience's right than the high
# one.
# Out: one "ok NAME" / "not ok NAME" line per check.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/drums-audio
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash
require_program "$TEST_BIN/audio_partial"

cat >"$work/four.score" <<'EOF_SCORE'
# the standard four, each drum in turn at 60 bpm, then drum 2 retuned during a rest
drums 32:D2 29:F2 26:A2 23:D3
tempo 60
R legato one_third mf 2 D2
L legato one_third mf 2 F2
R legato one_third mf 2 A2
L legato one_third mf 2 D3
tune 2 G2
rest 4
R legato one_third mf 2 @2
L legato one_third mf 2 @1
R legato one_third mf 2 @4
EOF_SCORE
"$daemon" check "$work/four.score" >"$work/check.out" 2>&1
check "check takes the four-drum passage" test $? -eq 0

# the primary impacts: time, drum, pitch_hz (by the header's column names)
primaries() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
        $col["primary"] == 1 { print $col["time"], $col["drum"], $col["pitch_hz"] }' "$1"
}
for sound in modal signal sample; do
    events=$work/$sound.csv audio=$work/$sound.wav
    "$daemon" render "$work/four.score" --sound "$sound" --events "$events" --audio "$audio" \
        >"$work/$sound.out" 2>&1
    check "$sound: the score renders" test $? -eq 0
    check "$sound: the events name the drum and its pitch" \
        bash -c "head -n 1 '$events' | tr ',' '\n' | grep -qx drum && head -n 1 '$events' | tr ',' '\n' | grep -qx pitch_hz"
    check "$sound: a set of several drums renders in stereo" \
        bash -c "'$TEST_BIN/audio_partial' '$audio' 1 1 110 >/dev/null 2>&1"
    worst=0 figures="" count=0 low_side="" high_side=""
    while read -r time drum pitch; do
        read -r hz cents _ <<<"$("$TEST_BIN/audio_partial" "$audio" -1 "$time" "$pitch" 2>/dev/null)"
        count=$((count + 1))
        figures+=" $drum:${pitch}Hz:${cents:-none}"
        check "$sound: drum $drum at $time s rings at ${hz:-none} Hz for $pitch Hz, ${cents:-?} cents off (within 17.2)" \
            awk -v c="${cents:-x}" 'BEGIN { exit !(c == c + 0 && c <= 17.2 && c >= -17.2) }'
        worst=$(awk -v w="$worst" -v c="${cents:-0}" 'BEGIN { c = c < 0 ? -c : c; print (c > w ? c : w) }')
        if [ "$drum" = 1 ] && [ -z "$low_side" ]; then
            read -r _ _ l <<<"$("$TEST_BIN/audio_partial" "$audio" 0 "$time" "$pitch" 2>/dev/null)"
            read -r _ _ r <<<"$("$TEST_BIN/audio_partial" "$audio" 1 "$time" "$pitch" 2>/dev/null)"
            low_side=$(awk -v l="${l:-0}" -v r="${r:-0}" 'BEGIN { print r - l }')
        fi
        if [ "$drum" = 4 ] && [ -z "$high_side" ]; then
            read -r _ _ l <<<"$("$TEST_BIN/audio_partial" "$audio" 0 "$time" "$pitch" 2>/dev/null)"
            read -r _ _ r <<<"$("$TEST_BIN/audio_partial" "$audio" 1 "$time" "$pitch" 2>/dev/null)"
            high_side=$(awk -v l="${l:-0}" -v r="${r:-0}" 'BEGIN { print r - l }')
        fi
    done < <(primaries "$events")
    echo "# $sound: drum:pitch:cents$figures; worst $worst cents"
    check "$sound: every one of the 7 notes is measured ($count)" test "$count" -eq 7
    check "$sound: the low drum (player's left) leans right (${low_side:-none} dB), the high one left (${high_side:-none} dB)" \
        awk -v a="${low_side:-x}" -v b="${high_side:-x}" 'BEGIN { exit !(a == a + 0 && b == b + 0 && a > 3 && b < -3) }'
done
exit "$failures"
