#!/usr/bin/env bash
# bench-rolls.sh — single-stroke rolls with the physics: the default rate per
# drum, and for a 3-second mf roll on a one-drum set of each size (32, 29, 26
# and 23 inches) at 6, 9 and 12 strokes per second the spread of the stroke
# onsets' intervals and of the forces (coefficients of variation) and the
# closest rebound after a stroke; then a pp<ff and an ff>pp roll's forces
# against single legato pp and ff strokes. The figures are those the unit
# tests tagged [roll-figures] measure (tests/unit/test_rolls.cpp), printed
# from the same code.
set -u
cd "$(dirname "$0")/../.."
units=${UNIT_TESTS:-build/unit-tests}
if [ ! -x "$units" ]; then
    echo "skip $units is not built"
    exit 0
fi
# Catch2 wraps a WARN message over indented lines ending with a blank one.
"$units" "[roll-figures]" 2>&1 | awk '
    /warning:$/ { open = 1; text = ""; next }
    open && /^$/ { open = 0; if (text ~ /^(default roll rates|roll )/) print text; next }
    open { sub(/^ +/, ""); text = text (text == "" ? "" : " ") $0 }'
