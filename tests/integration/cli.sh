#!/usr/bin/env bash
# cli.sh — the timpanistd command line (server/timpanistd.1, SYNOPSIS and
# OPTIONS): --help and --version, `check` on every shipped score and on broken
# ones, the FILE:LINE:COL error format, exit codes and the data directory
# lookup. Drives the built server/timpanistd; prints "ok NAME" or
# "not ok NAME" per check and exits non-zero when any check failed.
set -u
cd "$(dirname "$0")/../.."
unset TIMPANIST_DATA

bin=${TIMPANISTD:-server/timpanistd}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0

report() { # NAME STATUS
    if [ "$2" -eq 0 ]; then
        echo "ok $1"
    else
        echo "not ok $1"
        failures=$((failures + 1))
    fi
}

# Runs the daemon, keeping stdout, stderr and the exit code.
run() {
    "$bin" "$@" >"$tmp/out" 2>"$tmp/err"
    status=$?
}

# ---- help and version ------------------------------------------------------
run --help
missing=""
for word in serve render check --port --bind --data --scores --rate --verbose \
    --events --trajectory --audio --sound sample signal modal --motion --seed --humanize \
    --kinematic --gains --version 9000 127.0.0.1 TIMPANIST_DATA /impact /hit /subscribe \
    'FILE:LINE:COL' '0 success' '1 runtime failure' '2 bad usage'; do
    grep -qF -- "$word" "$tmp/out" || missing="$missing $word"
done
[ -n "$missing" ] && echo "# --help does not mention:$missing"
report "--help exits 0 and names every command, option, default and exit code" \
    $([ $status -eq 0 ] && [ -z "$missing" ]; echo $?)

run -h
cp "$tmp/out" "$tmp/short-help"
run --help
report "-h prints the same help as --help" \
    $([ $status -eq 0 ] && cmp -s "$tmp/out" "$tmp/short-help"; echo $?)

# The manual page names the options and OSC addresses --help names, and no
# others: options are the --words of the option lines, addresses the
# /words of the OSC tables (help) and of the OSC sections (man).
help_options() { grep -oE '(^|[ ,])--[a-z][a-z-]*' | grep -oE -- '--[a-z-]+' | sort -u; }
osc_words() { grep -oE '(^| )/[a-z][a-z/]*' | tr -d ' ' | sort -u; }
MANWIDTH=200 man -l server/timpanistd.1 >"$tmp/man" 2>/dev/null
"$bin" --help >"$tmp/help"
sed '/^OSC in/,$d' "$tmp/help" | help_options >"$tmp/help-options"
sed '/^OSC MESSAGES IN/,$d' "$tmp/man" | help_options >"$tmp/man-options"
sed -n '/^OSC in/,$p' "$tmp/help" | grep -v '^See ' | osc_words >"$tmp/help-osc"
sed -n '/^OSC MESSAGES IN/,/^LIMITS/p' "$tmp/man" | osc_words >"$tmp/man-osc"
options_differ=$(comm -3 "$tmp/help-options" "$tmp/man-options" | tr -d '\t' | tr '\n' ' ')
osc_differ=$(comm -3 "$tmp/help-osc" "$tmp/man-osc" | tr -d '\t' | tr '\n' ' ')
[ -n "$options_differ$osc_differ" ] && echo "# named by one of --help and timpanistd(1) only: $options_differ$osc_differ"
report "timpanistd(1) names the same $(wc -l <"$tmp/help-options") options and $(wc -l <"$tmp/help-osc") OSC addresses as --help" \
    $([ -s "$tmp/help-options" ] && [ -s "$tmp/help-osc" ] && [ -z "$options_differ$osc_differ" ]; echo $?)

for command in render check import serve; do
    run "$command" --help
    cp "$tmp/out" "$tmp/$command-help"
    sed -n "/^timpanistd $command\|^timpanistd \[$command\]/,/^\$/p" "$tmp/help" >"$tmp/$command-usage"
    report "timpanistd $command --help prints the usage --help gives it" \
        $([ $status -eq 0 ] && [ -s "$tmp/$command-usage" ] && grep -qF -f "$tmp/$command-usage" "$tmp/$command-help" &&
          [ "$(grep -cF -f "$tmp/$command-usage" "$tmp/$command-help")" -ge "$(wc -l <"$tmp/$command-usage")" ]; echo $?)
done

version=$(sed -n 's/^#define TP_VERSION "\(.*\)"/\1/p' server/shell/version.h)
run --version
report "--version prints timpanistd $version" \
    $([ $status -eq 0 ] && [ "$(cat "$tmp/out")" = "timpanistd $version" ]; echo $?)

# ---- check on the shipped scores -------------------------------------------
for score in data/scores/*.score; do
    name=$(basename "$score")
    run check "$score"
    notes=$(sed -n 's/^  notes *\([0-9]*\).*/\1/p' "$tmp/out")
    closest=$(sed -n 's/^  closest *\([0-9.]*\) s.*/\1/p' "$tmp/out")
    [ $status -eq 0 ] || cat "$tmp/err"
    report "check $name exits 0 with notes in it" \
        $([ $status -eq 0 ] && [ "${notes:-0}" -gt 0 ]; echo $?)
    report "$name keeps each hand's impacts 0.35 s apart or more" \
        $(awk -v c="${closest:-0}" 'BEGIN { exit !(c >= 0.35) }'; echo $?)
done

printf 'tempo 60\nramp 120 4\nR legato rim\nL accent centre ff\nrest\nR staccato one_third pp 0.5\n' \
    >"$tmp/ramp.score"
run check --verbose "$tmp/ramp.score"
onsets=$(awk '$1 ~ /^[0-9]+$/ && NF == 12 { printf "%s %s %s %s %s %s %s;", $1, $2, $3, $8, $9, $10, $11 }' "$tmp/out")
report "check --verbose lists each note's index, onset, hand, tempo, drum, pitch and stroke" \
    $([ $status -eq 0 ] && \
      [ "$onsets" = "0 1.0000 right 60.00 1 150.00 0;1 2.0000 left 75.00 1 150.00 0;2 3.4667 right 105.00 1 150.00 0;" ]; echo $?)

report "check summarises notes per hand, rests, end and tempo range" \
    $(grep -q 'notes *3 (left 1, right 2)' "$tmp/out" && grep -q 'rests *1' "$tmp/out" &&
      grep -q 'end *3.7524 s' "$tmp/out" && grep -q 'tempo *60.0 to 105.0 bpm' "$tmp/out"
      echo $?)

printf 'tempo 60\nrate 8\nR roll one_third p<f 1\nrest\nL legato centre\n' >"$tmp/roll.score"
run check --verbose "$tmp/roll.score"
strokes=$(awk '$1 ~ /^[0-9]+$/ && NF == 12 && $4 == "roll" { printf "%s%s ", substr($3, 1, 1), $11 }' "$tmp/out")
report "check --verbose lists a roll's strokes, hands alternating, numbered within its note" \
    $([ $status -eq 0 ] && [ "$strokes" = "r0 l1 r2 l3 r4 l5 r6 l7 " ]; echo $?)
report "check summarises a roll: notes, strokes per hand, rolls and their rate" \
    $(grep -q 'notes *2 (left 5, right 4 strokes)' "$tmp/out" &&
      grep -q 'rolls *1 (8 strokes, 8.00 to 8.00 strokes/s)' "$tmp/out"; echo $?)

# ---- check on broken scores: exit 2 and FILE:LINE:COL ----------------------
expect_error() { # NAME TEXT LINE COL
    printf '%b' "$2" >"$tmp/$1.score"
    run check "$tmp/$1.score"
    grep -q "^$tmp/$1.score:$3:$4: error: " "$tmp/err"
    local format=$?
    [ $format -eq 0 ] || { echo "# stderr:"; cat "$tmp/err"; }
    report "check on a score with $1 exits 2 with FILE:$3:$4: error:" \
        $([ $status -eq 2 ] && [ $format -eq 0 ]; echo $?)
}
expect_error "an unknown word" 'tempo 90\nR legato rim\nroll 4\n' 3 1
expect_error "a bad number" 'tempo 9O\n' 1 7
expect_error "an unknown location" 'R legato middle\n' 1 10
expect_error "a missing field" '# note\n\nL accent\n' 3 9
expect_error "an extra field" 'L accent rim ff 1 2\n' 1 19
expect_error "zero beats" 'R legato rim mf 0\n' 1 17
expect_error "an absurd tempo" 'tempo 1000\n' 1 7
expect_error "a ramp of zero beats" 'ramp 120 0\n' 1 10
expect_error "an unknown performer" 'performer nobody\n' 1 11
expect_error "start after the first note" 'R legato rim\nstart 2\n' 2 1
expect_error "CRLF lines and a BOM" '\xef\xbb\xbftempo 90\r\nR legato rimm\r\n' 2 10
expect_error "invalid UTF-8" '# caf\xe9\n' 1 6
expect_error "a drum size outside 20..34" 'drums 32:D2 40:F2\n' 1 13
expect_error "a pitch no drum is tuned to" 'drums 32:D2 29:F2\nR legato rim G2\n' 2 14
expect_error "a drum sounding before its pedal has moved" \
    'drums 29:F2 26:A2 23:D3\ntune 2 B2\nR legato rim @2\n' 3 14
expect_error "a turn the torso cannot make in time" \
    'drums 32:D2 29:F2 26:A2 23:D3\ntempo 240\nL legato rim @1\nR legato rim @4\n' 4 1
run render "$tmp/a turn the torso cannot make in time.score" --events "$tmp/unreached.csv"
report "render refuses a note the torso cannot turn to in time, writing nothing" \
    $([ $status -eq 2 ] && grep -q "the torso turns .* and needs" "$tmp/err" &&
        [ ! -e "$tmp/unreached.csv" ]
    echo $?)
printf 'drums 29:F2 26:A2 23:D3\nsetup german\nR legato one_third A2\nL legato one_third @1\n' \
    >"$tmp/front.score"
run render "$tmp/front.score" --events "$tmp/front.csv"
report "render plays every drum of a set" $([ $status -eq 0 ] &&
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
             $c["primary"] == 1 { d[$c["drum"]] = 1 } END { exit !(d[2] && d[1]) }' "$tmp/front.csv"
    echo $?)

performer=$(awk -F'\t' 'NR > 1 { print $5; exit }' data/gestures/index.tsv)
printf 'performer %s\ngrip french\nR legato rim\n' "$performer" >"$tmp/performer.score"
run check "$tmp/performer.score"
report "check accepts a performer of the gesture database ($performer)" \
    $([ -n "$performer" ] && [ $status -eq 0 ]; echo $?)

mkdir -p "$tmp/partial/gestures"
cp data/gestures/* "$tmp/partial/gestures/"
grep -v "^$performer-french-staccato-rim.bvh" data/gestures/index.tsv \
    >"$tmp/partial/gestures/index.tsv"
printf 'grip french\nR staccato centre\n  R staccato rim\n' >"$tmp/unit.score"
run check --data "$tmp/partial" "$tmp/unit.score"
report "check reports a note whose gesture unit the database lacks, at its line" \
    $([ $status -eq 2 ] && grep -q "^$tmp/unit.score:3:3: error: .*french staccato rim" \
      "$tmp/err"; echo $?)

run check "$tmp/no-such.score"
report "check on a missing file exits 2 naming the file" \
    $([ $status -eq 2 ] && grep -qF "$tmp/no-such.score" "$tmp/err"; echo $?)

# ---- bad usage: exit 2 -------------------------------------------------------
usage_case() { # NAME ARGS...
    local name=$1
    shift
    run "$@"
    report "$name exits 2 with an error" \
        $([ $status -eq 2 ] && grep -q 'error:' "$tmp/err"; echo $?)
}
usage_case "an unknown option to check" check --bogus data/scores/demo.score
usage_case "check without a score" check
usage_case "check with two scores" check data/scores/demo.score data/scores/demo.score
usage_case "an unknown command" play data/scores/demo.score
usage_case "--version with an argument" --version now
usage_case "--data without a directory" check data/scores/demo.score --data

# ---- the data directory ------------------------------------------------------
run check --data "$tmp" data/scores/fig6-legato.score
report "check with a data directory lacking the database exits 1" \
    $([ $status -eq 1 ] && grep -q 'error' "$tmp/err"; echo $?)
TIMPANIST_DATA=$tmp "$bin" check data/scores/fig6-legato.score >/dev/null 2>&1
env_status=$?
TIMPANIST_DATA=$tmp "$bin" --data data check data/scores/fig6-legato.score >/dev/null 2>&1
option_status=$?
report "TIMPANIST_DATA is used, and --data before the command word overrides it" \
    $([ $env_status -eq 1 ] && [ $option_status -eq 0 ]; echo $?)
# Every note is played as written, or the score is refused (the engine's
# one validation, as render and the daemon apply it).
{ echo "tempo 60"; for i in $(seq 12); do echo "  R legato one_third mf 0.15"; done; } >"$tmp/close.score"
run check "$tmp/close.score"
report "check refuses one hand's notes too close, at FILE:LINE:COL of the note" \
    $([ $status -eq 2 ] && grep -q "^$tmp/close.score:3:3: error: note 1: the right hand's previous stroke (note 0) is 0.150 s before; a legato mf stroke at 60 bpm needs [0-9.]* s" "$tmp/err"; echo $?)
run render "$tmp/close.score" --events "$tmp/close.csv"
report "render refuses the same score with the same message, writing nothing" \
    $([ $status -eq 2 ] && grep -q "^$tmp/close.score:3:3: error: note 1: " "$tmp/err" && [ ! -e "$tmp/close.csv" ]; echo $?)
{ echo "tempo 60"; for i in $(seq 6); do echo "R legato one_third mf 0.5"; echo "L legato one_third mf 0.5"; done; } >"$tmp/alternate.score"
run check "$tmp/alternate.score"
report "the same notes shared by both hands pass (the rule is per hand)" $status
printf 'grip german\nR legato rim\ngrip french\nL legato rim\n' >"$tmp/grips.score"
run check "$tmp/grips.score"
report "check refuses a grip that changes within the score, as render does" \
    $([ $status -eq 2 ] && grep -q "^$tmp/grips.score:4:1: error: note 1: the grip changes from german (line 2) to french" "$tmp/err"; echo $?)

run -v check data/scores/fig6-legato.score --data=data
report "-v and --data=DIR are read on either side of the command word" \
    $([ $status -eq 0 ] && grep -q '^ *3 ' "$tmp/out"; echo $?)

[ $failures -eq 0 ]
