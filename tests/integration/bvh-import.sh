#!/usr/bin/env bash
# The motion files of `timpanistd render --motion` read back by an independent
# BVH parser (PyPI bvh, installed here with pip into a venv under build/):
# frames and frame time, the arms' channel orders, no Euler singularity within
# reach, no rotation channel jumping more than 20 deg between frames, and the
# stick tips by the parser's own kinematics where the simulation put them.
# Renders: the demo (physics), loud fast strokes of the tallest performer with
# the French grip, a physics rate whose default motion rate is a divisor, and
# the plan alone at an exact --motion-rate. Prints "skip" when PyPI cannot be
# reached.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/bvh-import
venv=build/venv-bvh
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import bvh' 2>/dev/null; then
    rm -rf "$venv"
    python3 -m venv "$venv" >"$work/venv.log" 2>&1 &&
        "$venv/bin/pip" install --quiet --disable-pip-version-check bvh==0.3 >>"$work/venv.log" 2>&1 ||
        { echo "skip PyPI is unreachable (pip install bvh into $venv failed)"; exit 0; }
fi
parser=("$venv/bin/python" tests/integration/bvh_check.py)

# checks NAME MOTION FRAME_TIME [TRAJECTORY]: the parser's checks, named.
checks() {
    local name=$1
    shift
    "${parser[@]}" "$@" >"$work/$name.out" 2>&1
    grep '^#' "$work/$name.out"
    relay_checks "$work/$name.out" "$name"
    grep -q '^ok ' "$work/$name.out" || { echo "not ok $name: the parser ran"; failures=$((failures + 1)); }
}

"$daemon" render data/scores/demo.score --motion "$work/demo.bvh" \
    --trajectory "$work/demo.csv" 2>"$work/demo.err"
check "render of the demo with --motion and --trajectory exits 0" test $? -eq 0
checks demo "$work/demo.bvh" 0.002 "$work/demo.csv"

cat >"$work/loud.score" <<'SCORE'
performer carl
grip french
tempo 150
R accent rim ff
L accent rim ff
R vertical_accent centre ff
L vertical_accent centre ff
R accent one_third ff 0.5
L staccato rim ff 0.5
tempo 200
R accent rim ff
L accent rim ff
R legato centre ff
L tenuto one_third ff
R vertical_accent rim ff
L accent centre ff
SCORE
"$daemon" render "$work/loud.score" --motion "$work/loud.bvh" --trajectory "$work/loud.csv" \
    2>"$work/loud.err"
check "render of loud fast French strokes by carl exits 0" test $? -eq 0
checks loud "$work/loud.bvh" 0.002 "$work/loud.csv"

"$daemon" render data/scores/fig8-mixed.score --rate 1500 --motion "$work/rate.bvh" \
    2>"$work/rate.err"
check "render at --rate 1500 exits 0" test $? -eq 0
checks rate-1500 "$work/rate.bvh" 0.002

"$daemon" render data/scores/fig8-mixed.score --kinematic --motion-rate 120 \
    --motion "$work/plan.bvh" 2>"$work/plan.err"
check "the plan alone at --motion-rate 120 exits 0" test $? -eq 0
checks plan "$work/plan.bvh" 0.00833333

exit $((failures > 0))
