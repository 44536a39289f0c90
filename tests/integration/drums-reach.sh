#!/usr/bin/env bash
# drums-reach.sh — the performer reaches every drum of the standard four
# (32:D2 29:F2 26:A2 23:D3), through `timpanistd render`: for every performer,
# grip and setup, a passage moving between adjacent drums every beat at
# 120 bpm and one between the outer two every beat at 60 bpm (hands
# alternating, each on the drums of its side), and a roll on each drum.
# Checks: every primary impact on the scored drum and hand, its r/a within
# 0.05 of the location's (one_third, 0.667), onsets within 2 ms RMS and 5 ms
# at worst, no watchdog reset, the passage's forces even (CV within 5 %: a
# mf stroke on a side drum strikes as hard as on the one in front); each roll's inter-onset and force CV within
# 8 %, no second contact within 30 ms of a roll stroke. The figures are
# printed ("# ..."). The two arms on one torso (the daemon's simulation) are
# checked by the unit test "the torso carries every performer's strokes to
# every drum of the standard four".
# Out: one "ok NAME" / "not ok NAME" line per check.
set -u
cd "$(dirname "$0")/../.."
daemon=${TIMPANISTD:-server/timpanistd}
work=tests/out/drums-reach
rm -rf "$work" && mkdir -p "$work"
failures=0

. tests/integration/lib.bash

performers=$(awk -F'\t' 'NR > 1 { print $5 }' data/gestures/index.tsv | sort -u)
adjacent="1 2 1 2 2 3 2 3 3 4 3 4 2 3 2 3 1 2 1 2"
outer="1 4 1 4 1 4 1 4"

# passage WHO GRIP SETUP TEMPO SLOTS...: slots counted from the player's left
# (the german setup lists the drums from the right)
passage() {
    local who=$1 grip=$2 setup=$3 tempo=$4 i=0 slot drum hand
    shift 4
    printf 'performer %s\ngrip %s\ndrums 32:D2 29:F2 26:A2 23:D3\nsetup %s\ntempo %s\n' \
        "$who" "$grip" "$setup" "$tempo"
    for slot in "$@"; do
        hand=L && [ $((i % 2)) = 1 ] && hand=R
        drum=$slot && [ "$setup" = german ] && drum=$((5 - slot))
        echo "$hand legato one_third mf @$drum"
        i=$((i + 1))
    done
}

# figures NOTES CSV: "missing wrong_drum wrong_hand worst_r rms_ms max_ms force_cv" of
# the primaries against check -v's notes (index onset hand ... drum)
figures() {
    awk -F, 'NR == FNR { split($0, a, " "); on[a[1]] = a[2]; hand[a[1]] = a[3]; drum[a[1]] = a[4]; n++; next }
        FNR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["primary"] == 1 && $c["note"] >= 0 && !($c["note"] in got) {
            k = $c["note"]; got[k] = 1; m++
            e = $c["time"] - on[k]; ss += e * e; if (e < 0) e = -e; if (e > mx) mx = e
            wd += $c["drum"] != drum[k]; wh += $c["hand"] != hand[k]
            r = $c["r"] - 0.667; if (r < 0) r = -r; if (r > mr) mr = r
            f = $c["force"]; fs += f; fss += f * f }
        END { fm = m ? fs / m : 0
              printf "%d %d %d %.3f %.2f %.2f %.2f\n", n - m, wd, wh, mr, m ? 1000 * sqrt(ss / m) : 0, 1000 * mx,
                     fm ? 100 * sqrt(fss / m - fm * fm) / fm : 0 }' "$1" "$2"
}

for who in $performers; do
    for grip in german french; do
        for setup in american german; do
            for p in adjacent outer; do
                name=$who-$grip-$setup-$p
                if [ $p = adjacent ]; then tempo=120 slots=$adjacent; else tempo=60 slots=$outer; fi
                # shellcheck disable=SC2086
                passage "$who" "$grip" "$setup" "$tempo" $slots >"$work/$name.score"
                "$daemon" check -v "$work/$name.score" |
                    awk '$1 ~ /^[0-9]+$/ && NF >= 10 { print $1, $2, $3, $9 }' >"$work/$name.notes"
                "$daemon" render "$work/$name.score" --events "$work/$name.csv" 2>"$work/$name.err"
                status=$?
                read -r missing wrong_drum wrong_hand worst_r rms_ms max_ms force_cv \
                    < <(figures "$work/$name.notes" "$work/$name.csv")
                echo "# $name: $missing missing, $wrong_drum on another drum, r/a error" \
                    "$worst_r at worst, onsets $rms_ms ms RMS, $max_ms ms at worst, force CV $force_cv %"
                check "$name: rendered without a reset" \
                    bash -c "[ $status -eq 0 ] && ! grep -q 'reset' '$work/$name.err'"
                check "$name: every primary on its drum and hand" \
                    test "$missing $wrong_drum $wrong_hand" = "0 0 0"
                check "$name: r/a within 0.05, onsets within 2 ms RMS and 5 ms" \
                    awk -v r="$worst_r" -v s="$rms_ms" -v m="$max_ms" \
                    'BEGIN { exit !(r <= 0.05 && s <= 2 && m <= 5) }'
                check "$name: every stroke (mf, on whichever drum) at one force, CV within 5 %" \
                    awk -v f="$force_cv" 'BEGIN { exit !(f <= 5) }'
            done
        done
    done
done

# a roll on each drum, each performer and grip: even onsets and forces, on
# the beating spot, no buzz
for who in $performers; do
    for grip in german french; do
        name=$who-$grip-rolls
        printf 'performer %s\ngrip %s\ndrums 32:D2 29:F2 26:A2 23:D3\n' "$who" "$grip" >"$work/$name.score"
        printf 'L roll one_third mf 2 @1\nrest 0.5\nR roll one_third mf 2 @2\nrest 0.5\nL roll one_third mf 2 @3\nrest 0.5\nR roll one_third mf 2 @4\n' \
            >>"$work/$name.score"
        "$daemon" render "$work/$name.score" --events "$work/$name.csv" 2>"$work/$name.err"
        status=$?
        awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            { t = $c["time"] }
            $c["primary"] == 1 { n = $c["note"]; k[n]++; T[n, k[n]] = t; F[n, k[n]] = $c["force"]
                                 D[n] = $c["drum"]; r = $c["r"] - 0.667; if (r < 0) r = -r; if (r > mr) mr = r; last = t }
            $c["primary"] == 0 && $c["note"] >= 0 && t - last < 0.030 { buzz++ }
            END { for (n = 0; n < 4; n++) {
                      m = k[n]; s = ss = fs = fss = 0
                      for (i = 2; i <= m; i++) { d = T[n, i] - T[n, i - 1]; s += d; ss += d * d }
                      for (i = 1; i <= m; i++) { fs += F[n, i]; fss += F[n, i] ^ 2 }
                      mu = s / (m - 1); fm = fs / m
                      printf "roll %d %d %d %.2f %.2f %.2f\n", n, D[n], m, 100 * sqrt(ss / (m - 1) - mu * mu) / mu,
                             100 * sqrt(fss / m - fm * fm) / fm, 1 / mu }
                  printf "spot %.3f %d\n", mr, buzz + 0 }' "$work/$name.csv" >"$work/$name.figures"
        awk -v name="$name" '$1 == "roll" { printf "# %s: roll on drum %d, %d strokes at %.2f a second, inter-onset CV %.2f %%, force CV %.2f %%\n", name, $3, $4, $7, $5, $6 }
            $1 == "spot" { printf "# %s: r/a error %.3f at worst, %d second contacts within 30 ms\n", name, $2, $3 }' "$work/$name.figures"
        check "$name: rendered without a reset" \
            bash -c "[ $status -eq 0 ] && ! grep -q 'reset' '$work/$name.err'"
        check "$name: each roll on its drum, 6 strokes or more" \
            awk '$1 == "roll" && ($3 != $2 + 1 || $4 < 6) { bad = 1 } $1 == "roll" { n++ } END { exit !(n == 4 && !bad) }' \
            "$work/$name.figures"
        check "$name: inter-onset and force CV within 8 %" \
            awk '$1 == "roll" && ($5 > 8 || $6 > 8) { bad = 1 } END { exit bad }' "$work/$name.figures"
        check "$name: r/a within 0.05, no second contact within 30 ms of a stroke" \
            awk '$1 == "spot" { exit !($2 <= 0.05 && $3 == 0) }' "$work/$name.figures"
        check "$name: slower on the low drum than on the high one" \
            awk '$1 == "roll" { rate[$3] = $7 } END { exit !(rate[1] < rate[4]) }' "$work/$name.figures"
    done
done

exit $((failures > 0))
