#!/usr/bin/env bash
# MIDI in on a set of drums: a part on the standard four (D2 A2 F2 D3, then
# G2 and C3 by the pedal), written by mido, imported into the set with the
# fewest retunings, and rendered: each primary impact within 2 ms RMS of its
# note-on, at its MIDI pitch. The import's choices for this part are checked
# in tests/integration/midi.sh.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/midi-sets
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

python=$(OUT=$work mido_python)
[ -n "$python" ] || { echo "skip PyPI is unreachable (pip install mido failed)"; exit 0; }
parts=("$python" tests/integration/midi_parts.py)
"${parts[@]}" write "$work"

if ! "$daemon" render "$work/four-drums.mid" --events "$work/four-drums.csv" 2>"$work/render.err"; then
    cat "$work/render.err"
    check "render four-drums.mid" false
    exit 1
fi
"$daemon" check -v "$work/four-drums.mid" >"$work/four-drums.check" 2>&1
check "check -v four-drums.mid" test $? -eq 0
"${parts[@]}" compare "$work/four-drums.mid" "$work/four-drums.csv" "$work/four-drums.check" >"$work/cmp"
grep '^#' "$work/cmp"
relay_checks "$work/cmp"
exit $((failures > 0))
