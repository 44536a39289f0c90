#!/usr/bin/env bash
# bench-roll-hairpins.sh — a 4-beat pp<ff and ff>pp roll at 60 bpm on the
# 26-inch drum through `render`, for both grips, the three performers and 6,
# 8 and 10 strokes/s (36 rolls), against single legato pp and ff strokes of
# the same grip and performer: the first and last stroke's force, the steps
# that do not grow (a crescendo) or fall (a diminuendo) from the stroke
# before, and the strokes that met the head again within 30 ms (a buzz).
# Figures only, about 2 CPU-minutes.
set -u
# shellcheck source=tests/bench/render-bench.bash
source "$(dirname "$0")/render-bench.bash"
render_bench_start bench-roll-hairpins

# render_score NAME TEXT: the score's events CSV, or nothing when it fails
render_score() {
    printf '%b' "$2" >"$out/$1.score"
    "$daemon" render "$out/$1.score" --events "$out/$1.csv" 2>"$out/$1.err" && echo "$out/$1.csv"
}

# first_force CSV: the force of the first primary contact, N
first_force() {
    awk -F, '$4 == 1 { print $10; exit }' "$1"
}

for grip in german french; do
    for performer in anna boris carl; do
        head="performer $performer\ngrip $grip\ndrums 26:A2\ntempo 60\n"
        pp=$(first_force "$(render_score "$grip-$performer-pp" "${head}R legato one_third pp 2\n")")
        ff=$(first_force "$(render_score "$grip-$performer-ff" "${head}R legato one_third ff 2\n")")
        for rate in 6 8 10; do
            for hairpin in 'pp<ff' 'ff>pp'; do
                name="$grip-$performer-$rate-${hairpin/[<>]/-}"
                csv=$(render_score "$name" "${head}rate $rate\nR roll one_third $hairpin 4\n")
                [ -n "$csv" ] || { echo "$name failed: $(head -1 "$out/$name.err")"; continue; }
                awk -F, -v n="$grip $performer $rate $hairpin" -v pp="$pp" -v ff="$ff" \
                    -v up="$([ "$hairpin" = 'pp<ff' ] && echo 1 || echo 0)" '
                    NR == 1 { next }
                    $4 == 1 { k++; f[k] = $10; last[$2] = $1; next }
                    $2 in last && $1 - last[$2] < 0.030 { buzz++ }
                    END {
                        for (i = 2; i <= k; i++) wrong += up ? f[i] <= f[i - 1] : f[i] >= f[i - 1]
                        printf "hairpin %-22s %2d strokes %6.1f -> %6.1f N (single pp %.1f, ff %.1f N: ends %+5.1f %%, %+5.1f %%)  %d of %d steps the wrong way  buzz %d\n",
                            n, k, f[1], f[k], pp, ff,
                            100 * ((up ? f[1] : f[k]) / pp - 1), 100 * ((up ? f[k] : f[1]) / ff - 1),
                            wrong, k - 1, buzz
                    }' "$csv"
            done
        done
    done
done
