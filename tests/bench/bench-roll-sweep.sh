#!/usr/bin/env bash
# bench-roll-sweep.sh — a 4-second single-stroke roll through `render` for
# every grip, performer, drum of the standard four (one-drum sets), dynamic
# (pp, p, mf, f, ff) and rate (6, 9, 12 strokes/s): 360 rolls. For each, the
# strokes struck, the mean force, the force and inter-onset coefficients of
# variation (from the third stroke on: the first two start from rest), the
# worst onset against the roll's even grid, and the strokes that met the head
# again within 30 ms (a buzz), and the mean force against a single legato
# stroke of the dynamic on the drum (render matches the roll's to it, and
# warns of a roll more than 3 % softer). Then, per grip, how many rolls
# break each of the evenness criteria (CV above 8 %, any buzz, an onset off
# by more than 5 ms) and how many are within 3 % of the single stroke's
# force. Figures only, about 10 CPU-minutes; ROLL_SWEEP_JOBS renders at once
# (default 2).
set -u
# shellcheck source=tests/bench/render-bench.bash
source "$(dirname "$0")/render-bench.bash"
render_bench_start bench-roll-sweep

# single_force GRIP PERFORMER DRUM DYNAMIC NAME: the force of one single legato
# stroke of the dynamic on the drum, N
single_force() {
    printf 'performer %s\ngrip %s\ndrums %s\ntempo 60\nR legato one_third %s 2\n' \
        "$1" "$2" "$3" "$4" >"$out/$5-single.score"
    "$daemon" render "$out/$5-single.score" --events "$out/$5-single.csv" 2>/dev/null &&
        awk -F, '$4 == 1 { print $10; exit }' "$out/$5-single.csv"
}

# one_roll GRIP PERFORMER DRUM DYNAMIC RATE: one line of figures
one_roll() {
    local grip=$1 performer=$2 drum=$3 dynamic=$4 rate=$5
    local name="$grip-$performer-${drum/:/_}-$dynamic-$rate"
    printf 'performer %s\ngrip %s\ndrums %s\ntempo 60\nrate %s\nR roll one_third %s 4\n' \
        "$performer" "$grip" "$drum" "$rate" "$dynamic" >"$out/$name.score"
    if ! "$daemon" render "$out/$name.score" --events "$out/$name.csv" 2>"$out/$name.err"; then
        printf '%-8s %-6s %-7s %-3s %2s  failed: %s\n' "$grip" "$performer" "$drum" "$dynamic" \
            "$rate" "$(head -1 "$out/$name.err")"
        return
    fi
    local single warned=0
    single=$(single_force "$performer" "$grip" "$drum" "$dynamic" "$name")
    grep -q 'softer on average than single strokes' "$out/$name.err" && warned=1
    awk -F, -v g="$grip" -v p="$performer" -v d="$drum" -v y="$dynamic" -v r="$rate" \
        -v single="${single:-0}" -v warned="$warned" '
        NR == 1 { next }
        $4 == 1 { k++; t[k] = $1; f[k] = $10; last[$2] = $1; next }
        $2 in last && $1 - last[$2] < 0.030 && !seen[$2, last[$2]]++ { buzz++ }
        function cv(x, from, to,   i, n, s, q, m) {
            for (i = from; i <= to; i++) { n++; s += x[i]; q += x[i] * x[i] }
            m = s / n; return n > 1 && m > 0 ? sqrt(q / n - m * m > 0 ? q / n - m * m : 0) / m : 0
        }
        END {
            for (i = 3; i <= k; i++) { fs += f[i]; gap[i] = t[i] - t[i - 1] }
            worst = 0
            for (i = 1; i <= k; i++) {
                e = t[i] - (1 + (i - 1) / r); e = e < 0 ? -e : e; if (e > worst) worst = e
            }
            mean = fs / (k - 2)
            printf "%-8s %-6s %-7s %-3s %2s  %2d strokes %6.1f N  force CV %5.1f %%  inter-onset CV %5.1f %%  worst onset %5.1f ms  buzz %2d  vs single %+5.1f %%  warned %d\n",
                g, p, d, y, r, k, mean, 100 * cv(f, 3, k), 100 * cv(gap, 3, k), 1000 * worst, buzz,
                (single > 0 ? 100 * (mean / single - 1) : 0), warned
        }' "$out/$name.csv"
}
export -f one_roll single_force
export daemon out

for grip in german french; do
    for performer in anna boris carl; do
        for drum in 32:D2 29:F2 26:A2 23:D3; do
            for dynamic in pp p mf f ff; do
                for rate in 6 9 12; do echo "$grip $performer $drum $dynamic $rate"; done
            done
        done
    done
done | xargs -P "${ROLL_SWEEP_JOBS:-2}" -L1 bash -c 'one_roll "$@"' _ | sort >"$out/sweep.txt"
cat "$out/sweep.txt"
awk '
    { grip = $1; n[grip]++ }
    /failed:/ { failed[grip]++; next }
    { f = $12; o = $16; w = $20; b = $23; v = $26; warned = $29
      if (f > 8) cvf[grip]++; if (o > 8) cvo[grip]++; if (w > 5) late[grip]++
      if (b > 0) { buzzed[grip]++; strokes[grip] += b }
      if (f > fmax[grip]) fmax[grip] = f; if (o > omax[grip]) omax[grip] = o
      if (v >= -3 && v <= 3) level[grip]++
      else if (v < -3) { soft[grip]++; if (v < vmin[grip]) vmin[grip] = v; said[grip] += warned }
      else loud[grip]++ }
    END {
        for (g in n)
            printf "roll sweep %s: %d rolls; force CV > 8 %% in %d (largest %.1f %%), inter-onset CV > 8 %% in %d (largest %.1f %%), an onset > 5 ms off in %d, a buzz in %d (%d strokes), failed %d; mean force within 3 %% of a single legato stroke of its dynamic in %d, softer in %d (down to %.1f %%, render warned of %d), louder in %d\n",
                g, n[g], cvf[g], fmax[g], cvo[g], omax[g], late[g], buzzed[g], strokes[g], failed[g],
                level[g], soft[g], vmin[g], said[g], loud[g]
    }' "$out/sweep.txt" | sort
