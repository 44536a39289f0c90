#!/usr/bin/env bash
# MIDI in: `timpanistd import`, and `check` and `render` given a .mid.
# Parts written here by mido (PyPI, installed with pip into a venv under
# build/; "skip" when PyPI cannot be reached): format 0 and 1, a tempo map
# changing between and on note-ons, a 3/4 meter, velocities pp..ff, drums on
# channel 10 left out; each rendered, its primary impacts compared with
# mido's own note-on times (2 ms RMS), its pitches and dynamics with check
# -v. Malformed files of a few bytes, written by printf, for each error.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/midi
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

# ---- malformed files (no Python needed) ---------------------------------------

# refused NAME BYTES TEXT: check, render and import refuse the file with
# "FILE: error: ...TEXT" and exit status 2.
refused() {
    local name=$1 bytes=$2 text=$3 cmd out status
    printf "$bytes" >"$work/$name.mid"
    for cmd in check render import; do
        out=$("$daemon" $cmd "$work/$name.mid" 2>&1 >/dev/null)
        status=$?
        check "$cmd $name: exit 2" test "$status" -eq 2
        check "$cmd $name: $text" grep -qF "$work/$name.mid: error: $text" <<<"$out"
    done
}
H='MThd\0\0\0\6'
refused truncated-header 'MThd\0\0\0\6\0\0' 'truncated header chunk: 10 bytes, a header needs 14'
refused header-length 'MThd\377\377\377\377\0\0\0\1\1\340' 'header chunk length 4294967295 at byte 4'
refused format-2 "$H"'\0\2\0\1\1\340MTrk\0\0\0\4\0\377\57\0' 'format 2 at byte 8: expected 0 (one track) or 1 (tracks played together); format 2 (independent sequences) is not supported'
refused zero-division "$H"'\0\0\0\1\0\0MTrk\0\0\0\4\0\377\57\0' 'division 0 at byte 12'
refused smpte "$H"'\0\0\0\1\347\50MTrk\0\0\0\4\0\377\57\0' 'SMPTE division at byte 12 (25 frames per second, 40 pulses a frame) is not supported'
refused absurd-length "$H"'\0\0\0\1\1\340MTrk\177\0\0\0\0\220\60\100' "chunk 'MTrk' at byte 14 declares 2130706432 bytes, but only 4 follow its header"
refused truncated-chunk "$H"'\0\0\0\1\1\340MTrk\0\0' 'truncated chunk header at byte 14: 6 bytes left'
refused missing-track "$H"'\0\1\0\2\1\340MTrk\0\0\0\4\0\377\57\0' 'the header announces 2 tracks, but the file has 1 track chunks'
refused no-status "$H"'\0\0\0\1\1\340MTrk\0\0\0\10\0\60\100\0\377\57\0\0' 'track 1 (the chunk at byte 14): SMF error: bad status byte'
refused cut-event "$H"'\0\1\0\2\1\340MTrk\0\0\0\4\0\377\57\0MTrk\0\0\0\6\0\220\60\100\377\377' 'track 2 (the chunk at byte 26): End of buffer in extract_vlq()'
refused no-notes "$H"'\0\0\0\1\1\340MTrk\0\0\0\4\0\377\57\0' 'no notes in every track, every channel but 10 (drums)'
out=$("$daemon" import "$work/no-notes.mid" --channel 3 2>&1)
check "import --channel 3 names its selection" grep -qF 'no notes in every track, channel 3' <<<"$out"

# Running status (legal): the note-off of C3 is "60 00" after the note-on's status.
printf "$H"'\0\0\0\1\1\340MTrk\0\0\0\14\0\220\60\100\203\140\60\0\0\377\57\0' >"$work/running.mid"
"$daemon" import "$work/running.mid" >"$work/running.score" 2>"$work/running.err"
check "running status: imported" test $? -eq 0
check "running status: one note C3 lasting its quarter note" \
    grep -qx 'auto legato one_third 1 C3' "$work/running.score"
check "a score is still a score" bash -c "'$daemon' check data/scores/demo.score >/dev/null"

# ---- the command line ------------------------------------------------------------

check "import --help" bash -c "'$daemon' import --help | grep -qF -- '--channel N'"
out=$("$daemon" import "$work/running.mid" --channel 17 2>&1)
check "import --channel 17 refused" grep -qF "import: --channel needs a number 1..16 '17'" <<<"$out"
out=$("$daemon" import "$work/running.mid" --track 2 2>&1)
check "import --track 2 of one track refused" grep -qF 'no track 2: the file has 1' <<<"$out"
out=$("$daemon" import 2>&1)
check "import without a file refused" grep -qF 'import needs a MIDI file' <<<"$out"
out=$("$daemon" import data/scores/demo.score 2>&1)
check "import of a score refused" grep -qF "not a Standard MIDI File: expected 'MThd' at byte 0" <<<"$out"

# ---- parts written by mido -------------------------------------------------------

python=$(OUT=$work mido_python)
if [ -z "$python" ]; then
    echo "# PyPI is unreachable (pip install mido failed): the parts mido writes are not checked"
    exit $((failures > 0))
fi
parts=("$python" tests/integration/midi_parts.py)
"${parts[@]}" write "$work"
check "mido wrote the parts" test -s "$work/one-drum-f1.mid"

# round_trip NAME: check -v and render --events of NAME.mid, compared with its note-ons.
round_trip() {
    local name=$1
    "$daemon" check -v "$work/$name.mid" >"$work/$name.check" 2>&1
    check "check $name.mid" test $? -eq 0
    "$daemon" render "$work/$name.mid" --events "$work/$name.csv" 2>"$work/$name.err"
    check "render $name.mid" test $? -eq 0
    "${parts[@]}" compare "$work/$name.mid" "$work/$name.csv" "$work/$name.check" >"$work/$name.cmp"
    grep '^#' "$work/$name.cmp"
    relay_checks "$work/$name.cmp"
}
round_trip one-drum-f0
round_trip one-drum-f1

"$daemon" import "$work/one-drum-f1.mid" -o "$work/one-drum-f1.score"
check "import -o writes the score" test -s "$work/one-drum-f1.score"
check "the score names its source and format" grep -qF "one-drum-f1.mid: MIDI format 1, 3 tracks" "$work/one-drum-f1.score"
check "the score has bar numbers" grep -qx '# bar 2' "$work/one-drum-f1.score"
# (mido stores 90 and 72 bpm as whole microseconds a quarter note)
check "the tempo map as tempo lines" bash -c "grep -qx 'tempo 89.999955' '$work/one-drum-f1.score' && grep -qx 'tempo 72.0000288' '$work/one-drum-f1.score'"
check "the drums of channel 10 are left out" bash -c "! grep -q 'D2' '$work/one-drum-f1.score'"
"$daemon" import "$work/one-drum-f1.mid" --channel 10 >"$work/drums-only.score"
check "--channel 10 takes them" bash -c "grep -c 'legato one_third .* D2$' '$work/drums-only.score' | grep -qx 12"
"$daemon" import "$work/one-drum-f1.mid" --track 3 >"$work/track3.score" 2>&1
check "--track 3 alone is the drums' channel, left out" grep -qF 'no notes in track 3, every channel but 10' "$work/track3.score"
"$daemon" import "$work/one-drum-f1.mid" --track 2 >"$work/track2.score"
check "--track 2 is the part" cmp -s <(grep -v '^#' "$work/track2.score") <(grep -v '^#' "$work/one-drum-f1.score")
check "render of the imported score = render of the .mid" bash -c \
    "'$daemon' render '$work/one-drum-f1.score' --events '$work/from-score.csv' && cmp -s '$work/from-score.csv' '$work/one-drum-f1.csv'"

# A .mid is known by its header, not its name.
cp "$work/one-drum-f0.mid" "$work/part-without-suffix"
check "a MIDI file without .mid" bash -c "'$daemon' check '$work/part-without-suffix' >/dev/null"

# the standard four: D2 A2 F2 D3 G2 C3 need two retunings (the 20-inch holds none)
"$daemon" import "$work/four-drums.mid" >"$work/four-drums.score"
check "four-drums: the standard four, tuned as first played" grep -qx 'drums 32:D2 29:F2 26:A2 23:D3' "$work/four-drums.score"
check "four-drums: two retunings, each after the drum's last note at its old pitch" \
    cmp -s <(grep -A1 '^tune' "$work/four-drums.score" | grep -v '^--') \
    <(printf 'tune 2 G2\nauto legato one_third 1 D3\ntune 3 C3\nauto legato one_third 1 G2\n')
check "four-drums: every note at its MIDI pitch" cmp -s \
    <(grep '^auto ' "$work/four-drums.score" | grep -o '[A-G]b*[0-9]$') <(printf '%s\n' D2 A2 F2 D3 D2 A2 G2 D3 D2 C3 G2 D3)

# two notes at once are a double stop, the lower on the left (the drums' order)
"$daemon" import "$work/chord.mid" >"$work/chord.score"
check "a chord of two is a both" bash -c \
    "grep -qx 'both legato one_third 1 C3+E3' '$work/chord.score'"
out=$("$daemon" check -v "$work/chord.score" 2>&1)
check "check plays the double stop on two drums side by side, a hand on each" \
    grep -qx 'left 1 right 2 ' <(awk '$NF == "both" { print $3, $9 }' <<<"$out" | tr '\n' ' ')

# errors naming the bar and beat
refused_part() {
    local name=$1 text=$2 out
    out=$("$daemon" import "$work/$name.mid" 2>&1 >/dev/null)
    check "import $name: $text" grep -qF "$work/$name.mid: error: $text" <<<"$out"
}
refused_part chord3 'bar 1 beat 2: C3, E3 and G3 at once: a timpanist plays at most two notes at once'
refused_part too-low 'bar 1 beat 2: B0 (30.9 Hz) is outside every drum'
refused_part chromatic 'bar 1 beat 1.25: no set of up to five drums can be tuned to D2 in time'

# a tremolo is a roll, every note's hand `auto`, and the round trip puts each
# of its strokes on its note-on
"$daemon" import "$work/tremolo.mid" >"$work/tremolo.score"
check "a tremolo is named" grep -qx '# a tremolo of 8 notes of C3: a roll' "$work/tremolo.score"
check "a tremolo is one roll of its 8 notes' time" bash -c \
    "grep -qx 'auto roll one_third mf 2 C3' '$work/tremolo.score' && ! grep -q 'legato' '$work/tremolo.score'"
check "its 8 strokes a second are not the drum's roll rate: a rate line" grep -qx 'rate 8' "$work/tremolo.score"
check "every hand is auto" bash -c "! grep -q '^[RL] ' '$work/tremolo.score' '$work/four-drums.score' '$work/one-drum-f1.score'"
round_trip tremolo
"$daemon" import "$work/default-tremolo.mid" >"$work/default-tremolo.score"
check "a tremolo at the drum's own rate: no rate line" bash -c \
    "grep -q '^auto roll' '$work/default-tremolo.score' && ! grep -q '^rate' '$work/default-tremolo.score'"
round_trip default-tremolo
"$daemon" import "$work/fast-tremolo.mid" >"$work/fast-tremolo.score"
check "a tremolo of 12 a second writes its rate" grep -qx 'rate 12' "$work/fast-tremolo.score"
check "the rest of its last note's time is a rest" bash -c \
    "grep -A1 '^auto roll one_third mf 1.5 C3' '$work/fast-tremolo.score' | grep -qx 'rest 0.5'"
round_trip fast-tremolo
exit $((failures > 0))
