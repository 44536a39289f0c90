#!/usr/bin/env bash
# render-figures.sh — `make demo` and `make figures`: renders scores of
# data/scores/ with `timpanistd render` (the physics) and plots them with
# gnuplot into PNG files.
#
# usage: render-figures.sh demo|figures DAEMON DATA_DIR OUT_DIR
#   demo     DATA_DIR/scores/demo.score -> OUT_DIR/demo.wav, demo-events.csv,
#            demo-trajectory.csv, demo.bvh, demo-tips.png, demo-impact-map.png;
#            DATA_DIR/scores/four-drums.score (the standard four, a pedal
#            change) -> OUT_DIR/four-drums.wav (stereo), four-drums-events.csv,
#            four-drums-trajectory.csv, four-drums-tips.png, four-drums-map.png
#   figures  the paper's Figure 6 (automatic against bad gains), Figure 7
#            (accelerando-decelerando), Figure 8 (legato and accents at a
#            changing tempo) and an impact map like Figure 9(c), as
#            OUT_DIR/fig6-gains.png, fig7-accel-decel.png, fig8-mixed.png,
#            fig9c-impact-map.png, the impacts on every drum of
#            four-drums.score as drums-map.png, and the ready stance in a live session
#            over OSC (`timpanistd serve` and $BENCH_OSC session, see
#            tests/bench/osc/bench-osc.c) as ready-stance.png (their data in
#            OUT_DIR/figures/)
set -euo pipefail
mode=$1 daemon=$2 data=$3 out=$4
here=$(dirname "$0")
scores=$data/scores
mkdir -p "$out"

# Servo gains that are deliberately wrong for Figure 6: an elbow spring with
# no damping at all, the kind of hand-tuning failure the paper shows (the
# arm no longer returns to the same state between strokes, so the strokes
# differ and one comes out far louder than the others).
bad_gains=(--gains elbow_flex:45:0)
bad_label="elbow 45 N m/rad, no damping"

render() { # SCORE PREFIX [OPTIONS...]: events and trajectory of one render
    local score=$1 prefix=$2
    shift 2
    "$daemon" render "$scores/$score.score" --data "$data" \
        --events "$prefix-events.csv" --trajectory "$prefix-trajectory.csv" "$@"
}

plot_tips() { # PREFIX TITLE PANELS PNG
    gnuplot -e "traj='$1-trajectory.csv'; events='$1-events.csv'; title='$2'; panels='$3'; out='$4'" \
        "$here/tip-height.gp"
}

plot_map() { # PREFIX PNG
    gnuplot -e "events='$1-events.csv'; radius=0.33; out='$2'" "$here/impact-map.gp"
}

# The sizes of a score's `drums` line by place, and its places from the
# player's left to right (the german setup lists them from the right).
set_sizes() { # SCORE
    awk '$1 == "drums" { for (i = 2; i <= NF && $i !~ /^#/; i++) { split($i, d, ":"); printf "%s ", d[1] } }' "$1"
}
set_order() { # SCORE
    local n
    n=$(set_sizes "$1" | wc -w)
    if grep -qE '^setup[[:space:]]+german' "$1"; then seq -s ' ' "$n" -1 1; else seq -s ' ' 1 "$n"; fi
}

plot_drums() { # SCORE PREFIX TITLE PNG: every drum's impacts, a panel each
    local sizes order pitches
    sizes=$(set_sizes "$1") order=$(set_order "$1")
    pitches=$(awk -F, -v n="$(wc -w <<<"$sizes")" '
        NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
        $col["primary"] == 1 { d = $col["drum"]; if (!(d in first)) first[d] = $col["pitch_hz"]; last[d] = $col["pitch_hz"] }
        END { for (d = 1; d <= n; d++) printf "%s %s ", (d in first ? first[d] : 0), (d in last ? last[d] : 0) }' \
        "$2-events.csv")
    gnuplot -e "events='$2-events.csv'; sizes='$sizes'; order='$order'; pitches='$pitches'; title='$3'; out='$4'" \
        "$here/drums-map.gp"
}

demo() {
    render demo "$out/demo" --audio "$out/demo.wav" --motion "$out/demo.bvh"
    plot_tips "$out/demo" "demo.score: stick-tip heights" split "$out/demo-tips.png"
    plot_map "$out/demo" "$out/demo-impact-map.png"
    echo "wrote $out/demo.wav, $out/demo-events.csv, $out/demo-trajectory.csv," \
        "$out/demo.bvh, $out/demo-tips.png, $out/demo-impact-map.png"
    render four-drums "$out/four-drums" --audio "$out/four-drums.wav"
    plot_tips "$out/four-drums" "four-drums.score: stick-tip heights" split "$out/four-drums-tips.png"
    plot_drums "$scores/four-drums.score" "$out/four-drums" \
        "four-drums.score: the impacts on each drum, left to right as the player sees them" \
        "$out/four-drums-map.png"
    echo "wrote $out/four-drums.wav, $out/four-drums-events.csv," \
        "$out/four-drums-trajectory.csv, $out/four-drums-tips.png, $out/four-drums-map.png"
}

figures() {
    local work=$out/figures
    mkdir -p "$work"
    render fig6-legato "$work/fig6-auto"
    render fig6-legato "$work/fig6-bad" "${bad_gains[@]}"
    gnuplot -e "auto_traj='$work/fig6-auto-trajectory.csv'; auto_events='$work/fig6-auto-events.csv'; bad_traj='$work/fig6-bad-trajectory.csv'; bad_events='$work/fig6-bad-events.csv'; bad_label='$bad_label'; out='$out/fig6-gains.png'" \
        "$here/fig6.gp"
    render fig7-accel-decel "$work/fig7"
    plot_tips "$work/fig7" "Legato strokes under accelerando and decelerando, 60-120-60 bpm (Figure 7)" \
        both "$out/fig7-accel-decel.png"
    render fig8-mixed "$work/fig8"
    plot_tips "$work/fig8" "Legato and accents at a changing tempo (Figure 8)" split \
        "$out/fig8-mixed.png"
    render impact-map "$work/impact-map"
    plot_map "$work/impact-map" "$out/fig9c-impact-map.png"
    render four-drums "$work/four-drums"
    plot_drums "$scores/four-drums.score" "$work/four-drums" \
        "The impacts on each drum of the standard four, left to right as the player sees them" \
        "$out/drums-map.png"
    ready_stance "$work"
    echo "wrote $out/fig6-gains.png, $out/fig7-accel-decel.png, $out/fig8-mixed.png," \
        "$out/fig9c-impact-map.png, $out/drums-map.png, $out/ready-stance.png"
}

# The tip heights of a live session over the loopback: a daemon on a free
# port, the session of bench-osc (hits from the ready pose, then from the
# ready stance at mf and pp), the plot.
ready_stance() {
    local work=$1 log=$1/ready-serve.log port="" pid
    "$daemon" serve --data "$data" --port 0 2>"$log" &
    pid=$!
    for _ in $(seq 200); do
        port=$(sed -n 's/.*listening on [0-9.]*:\([0-9]*\).*/\1/p' "$log")
        [ -n "$port" ] && break
        sleep 0.05
    done
    [ -n "$port" ] || { kill "$pid"; echo "the daemon did not start (see $log)" >&2; return 1; }
    "${BENCH_OSC:-build/bin/bench-osc}" "$port" session "$work/ready"
    kill -TERM "$pid"
    wait "$pid" || true
    gnuplot -e "tips='$work/ready-tips.csv'; marks='$work/ready-marks.csv'; out='$out/ready-stance.png'" \
        "$here/ready-stance.gp"
}

case $mode in
demo) demo ;;
figures) figures ;;
*)
    echo "usage: $0 demo|figures DAEMON DATA_DIR OUT_DIR" >&2
    exit 2
    ;;
esac
