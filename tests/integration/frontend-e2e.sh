#!/usr/bin/env bash
# frontend-e2e.sh — the Pd front end against the real daemon: timpanistd serve
# on a free port, and a headless real-time Pd (-nogui -nrt -nosound: it reads
# its sockets) running tests/pd/frontend/stroke-test.pd, which plays one stroke
# through the abstractions the main patch uses (tp-client, tp-mapping) and
# renders the impact with [membrane~]; then a score file sent as /score/text
# through tp-score-text (tests/pd/frontend/score-text-test.pd). Bounded in time; the daemon is stopped
# at the end. Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-e2e
mkdir -p "$out"
rm -f tests/out/frontend-stroke.wav

frontend_ports "$out" frontend-e2e

timeout 40 "${TIMPANISTD:-server/timpanistd}" serve --port "$daemon_port" --data data >"$out/daemon.log" 2>&1 &
daemon_pid=$!
trap 'kill "$daemon_pid" 2>/dev/null; wait "$daemon_pid" 2>/dev/null' EXIT

timeout 30 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open tests/pd/frontend/stroke-test.pd >"$out/pd.log" 2>&1
pd_status=$?

failed=0
log=$out/pd.log
check "the daemon answers tp-client's /ping" grep -q '^from-daemon: pong' "$log"
check "the stroke's /impact reaches Pd through tp-client" \
    grep -qE '^from-daemon: impact right( [-0-9.e]+){6} -?[0-9]+ 1 150$' "$log"
check "tp-mapping turns it into a strike with r in 0..1 and positive velocity and force" \
    awk '/^mapped: strike / { ok = ($3 >= 0 && $3 <= 1 && $5 > 0 && $6 > 0) } END { exit !ok }' "$log"
peak=$(sed -nE 's/^peak: ([-0-9.e]+).*/\1/p' "$log" | head -n 1)
check "the impact renders non-silent audio through [membrane~] (peak ${peak:-none})" \
    awk -v p="${peak:-0}" 'BEGIN { exit !(p > 0.001) }'
check "the recording is written to tests/out/frontend-stroke.wav" test -s tests/out/frontend-stroke.wav
check "the daemon sent no /error" bash -c "! grep -q '^timpanistd: ' '$log'"
check "the test patch ends by itself before its 10 s bound" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -q 'stroke-test: timeout' '$log'"

# the score editor's way: a score file as one /score/text string
timeout 20 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open tests/pd/frontend/score-text-test.pd >"$out/score.log" 2>&1
check "the daemon loads a score sent by tp-score-text (/score/loaded 2 notes)" \
    grep -qE '^from-daemon: score loaded 2 [0-9.]+' "$out/score.log"
check "the daemon is still running at the end" kill -0 "$daemon_pid"
exit "$failed"
