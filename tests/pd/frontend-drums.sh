#!/usr/bin/env bash
# frontend-drums.sh — the front end's set of drums, with liblo's oscsend
# playing the daemon to tp-client's port (tests/pd/frontend/drums-test.pd):
# an /impact of a daemon that names no drum (one drum: the same in both
# channels, the membrane's own tuning), the /drum messages of a set of four
# (32, 29, 26, 23 inches at D2, F2, A2, D3, the low drum on the player's
# left), an /impact on each naming its drum and no pitch (the voice tuned by
# /drum alone), a pedal change of drum 2 to G2 by /drum, and an /impact on
# drum 4 carrying a pitch of its own (Eb3). build/bin/audio_partial measures
# the pitch of every note in the two recorded channels and each channel's
# level; tp-drumset's view of the set is printed by the patch.
# Checks: each note rings at its drum's pitch within 1 cent; the one drum is
# centred (left = right); each drum of the set is placed as the audience
# hears it, the equal-power gains of its azimuth atan(-y / 2 m) over 30
# degrees (the player's left is the audience's right) within 0.5 dB; the set
# is four drums, the pedal change retunes drum 2 and keeps the others.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-drums
mkdir -p "$out"
rm -f tests/out/frontend-drums.wav

frontend_ports "$out" frontend-drums
timeout 40 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open tests/pd/frontend/drums-test.pd >"$out/pd.log" 2>&1 &
pd_pid=$!
send() { oscsend localhost "$listen_port" "$@"; }
# the daemon's side; an /impact is HAND X Y R THETA VELOCITY FORCE NOTE DRUM PITCH_HZ
sleep 1.5
send /pong
sleep 0.5
send /impact sffffffi right 0.1 0.02 0.667 0.05 4.0 52.0 0
sleep 1.5
send /drum iffff 1 32 73.42 -0.15 -0.95
send /drum iffff 2 29 87.31 0.05 -0.33
send /drum iffff 3 26 110 0.05 0.33
send /drum iffff 4 23 146.83 -0.15 0.95
sleep 0.3
for drum in 1 2 3 4; do
    send /impact sffffffiif right 0.1 0.02 0.667 0.05 4.0 52.0 "$drum" "$drum" 0
    sleep 1.5
done
send /drum iffff 1 32 73.42 -0.15 -0.95
send /drum iffff 2 29 98 0.05 -0.33
send /drum iffff 3 26 110 0.05 0.33
send /drum iffff 4 23 146.83 -0.15 0.95
sleep 0.3
send /impact sffffffiif left 0.1 -0.02 0.667 -0.05 4.0 52.0 5 2 0
# drum 4 is heard 18 dB softer on the right, where drum 2 rings 4 dB louder:
# 3 s for drum 2 to die away (after 1.5 s its tail was in drum 4's
# right-channel peak, which a loaded machine moved by up to 0.55 dB); the
# last note's second of measurement still ends within the 13 s recorded
sleep 3
send /impact sffffffiif left 0.1 -0.02 0.667 -0.05 4.0 52.0 6 4 155.56
wait "$pd_pid"
pd_status=$?
log=$out/pd.log
wav=tests/out/frontend-drums.wav

failed=0
check "the test patch records 13 s and quits by itself with no error" \
    bash -c "[ $pd_status -eq 0 ] && [ -s '$wav' ] && ! grep -q 'drums-test: timeout' '$log' && ! grep -qE \"couldn't create|^error|warning\" '$log'"
mapfile -t onsets < <(sed -nE 's/^onset: ([0-9.]+)$/\1/p' "$log")
check "every /impact reached the patch (${#onsets[@]} of 7)" test "${#onsets[@]}" -eq 7
# note k: expected pitch, the drum's y (m; none for the one drum)
pitches=(149.43 73.42 87.31 110 146.83 98 155.56)
names=("one drum (its own tuning)" "drum 1, D2 from /drum" "drum 2, F2 from /drum" "drum 3, A2 from /drum"
    "drum 4, D3 from /drum" "drum 2 retuned to G2 by /drum" "drum 4, Eb3 from its /impact")
ys=(none -0.95 -0.33 0.33 0.95 -0.33 0.95)
for k in 0 1 2 3 4 5 6; do
    onset_s=$(awk -v ms="${onsets[$k]:-0}" 'BEGIN { printf "%.4f", ms / 1000 }')
    read -r hz cents _ <<<"$(build/bin/audio_partial "$wav" -1 "$onset_s" "${pitches[$k]}" 2>/dev/null)"
    check "${names[$k]}: rings at ${hz:-none} Hz for ${pitches[$k]}, ${cents:-?} cents off (within 1)" \
        awk -v c="${cents:-x}" 'BEGIN { exit !(c == c + 0 && c <= 1 && c >= -1) }'
    read -r _ _ left_db <<<"$(build/bin/audio_partial "$wav" 0 "$onset_s" "${pitches[$k]}" 2>/dev/null)"
    read -r _ _ right_db <<<"$(build/bin/audio_partial "$wav" 1 "$onset_s" "${pitches[$k]}" 2>/dev/null)"
    if [ "${ys[$k]}" = none ]; then
        expected=0
    else
        expected=$(awk -v y="${ys[$k]}" 'BEGIN { p = atan2(-y, 2) / (3.14159265 / 6); p = p > 1 ? 1 : p < -1 ? -1 : p
            a = 3.14159265 / 4 * (1 + p); printf "%.2f", 20 * log(sin(a) / cos(a)) / log(10) }')
    fi
    got=$(awk -v l="${left_db:-x}" -v r="${right_db:-x}" 'BEGIN { if (l == l + 0 && r == r + 0) printf "%.2f", r - l; else print "none" }')
    check "${names[$k]}: right - left ${got} dB, the place's ${expected} dB (within 0.5)" \
        awk -v g="$got" -v e="$expected" 'BEGIN { exit !(g == g + 0 && g - e <= 0.5 && e - g <= 0.5) }'
done
last_set=$(sed -n 's/^set: //p' "$log" | tail -n 6 | tr '\n' ';')
check "the set is four drums, drum 2 retuned to 98 Hz and the others kept (${last_set})" \
    test "$last_set" = "count 4;drum 1 32 73.42 -0.15 -0.95;drum 2 29 98 0.05 -0.33;drum 3 26 110 0.05 0.33;drum 4 23 146.83 -0.15 0.95;done;"
exit "$failed"
