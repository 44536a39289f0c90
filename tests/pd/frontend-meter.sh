#!/usr/bin/env bash
# frontend-meter.sh — the sound panel's level meter (tp-sound's right outlet,
# dBFS): tests/pd/frontend/meter-test.pd strikes three [tp-sound] panels once
# each, as the daemon's legato pp, mf and ff strokes, in `pd -batch` (logical
# time), and prints the highest level each meter showed and the level 2.5 s
# later. A mf stroke must read well up the -60..0 dBFS bar, the dynamics must
# read apart, and the meter must fall back at its 20 dB per 1.5 s.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-meter
mkdir -p "$out"
log=$out/pd.log

timeout 20 "$PD" "${PD_FLAGS[@]}" -batch -nrt -nosound -noprefs -stderr \
    -open tests/pd/frontend/meter-test.pd >"$log" 2>&1
pd_status=$?
level() { sed -nE "s/^$1: ([-0-9.e]+)$/\1/p" "$log" | head -n 1; }
pp=$(level peak-pp); mf=$(level peak-mf); ff=$(level peak-ff)
later_mf=$(level later-mf); end_pp=$(level end-pp)
between() { awk -v x="${1:-nan}" -v lo="$2" -v hi="$3" 'BEGIN { exit !(x == x + 0 && x >= lo && x <= hi) }'; }

failed=0
check "the test patch runs and quits with no error" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -qE \"couldn't create|error\" '$log'"
check "a mf stroke reads in the upper half of the bar, below clipping (${mf:-none} dBFS)" \
    between "$mf" -30 -3
check "pp, mf and ff read at least 3 dB apart (${pp:-none}, ${mf:-none}, ${ff:-none} dBFS)" \
    awk -v a="${pp:-0}" -v b="${mf:-0}" -v c="${ff:-0}" 'BEGIN { exit !(b - a >= 3 && c - b >= 3) }'
fall_mf=$(awk -v p="${mf:-0}" -v l="${later_mf:-0}" 'BEGIN { printf "%.1f", p - l }')
check "the mf reading falls back ${fall_mf} dB in 2.5 s (33 dB at 20 dB per 1.5 s, within 28..35)" \
    between "$fall_mf" 28 35
check "the meter rests at its -60 dBFS floor once the stroke has died away (${end_pp:-none})" \
    between "$end_pp" -60 -60
exit "$failed"
