#!/usr/bin/env bash
# frontend-ports.sh — the main patch and the score editor side by side in one
# real-time headless Pd (-nogui -nrt -nosound), against timpanistd serve on a
# free port: each patch's tp-client listens on a port of its own (main patch
# tp-listen-port + 0, score editor + 1, as 9001 and 9002 by default) and
# subscribes it, so both receive the daemon's /impact.
# tests/pd/frontend/two-clients-test.pd strikes until both have one.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-ports
mkdir -p "$out"
timpanistd=${TIMPANISTD:-server/timpanistd}

daemon_port=$(frontend_free_udp_port) && listen_port=$(frontend_free_udp_ports 2) || {
    echo "not ok frontend-ports: no free UDP port"; exit 1; }
editor_port=$((listen_port + 1))
frontend_ports_patch "$out/ports.pd" "$daemon_port" "$listen_port"

timeout 40 "$timpanistd" serve --port "$daemon_port" --data data >"$out/daemon.log" 2>&1 &
daemon_pid=$!
trap 'kill "$daemon_pid" 2>/dev/null; wait "$daemon_pid" 2>/dev/null' EXIT

timeout 25 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open patches/timpanist.pd -open patches/score-editor.pd \
    -open tests/pd/frontend/two-clients-test.pd >"$out/pd.log" 2>&1 &
pd_pid=$!
# which ports Pd holds while both patches are open
: >"$out/sockets.txt"
for _ in $(seq 40); do
    sleep 0.25
    ss -Hulnp "( sport = :$listen_port or sport = :$editor_port )" >>"$out/sockets.txt"
    grep -q ":$listen_port " "$out/sockets.txt" && grep -q ":$editor_port " "$out/sockets.txt" && break
done
wait "$pd_pid"
pd_status=$?

failed=0
log=$out/pd.log
check "the main patch's client listens on tp-listen-port ($listen_port)" \
    grep -qE ":$listen_port .*\"pd\"" "$out/sockets.txt"
check "the score editor's client listens on the next port ($editor_port)" \
    grep -qE ":$editor_port .*\"pd\"" "$out/sockets.txt"
check "the main patch receives the daemon's /impact" \
    grep -qE '^main-impact: impact right( [-0-9.e]+){6} -?[0-9]+ 1 150$' "$log"
check "the score editor receives the same /impact" \
    grep -qE '^editor-impact: impact right( [-0-9.e]+){6} -?[0-9]+ 1 150$' "$log"
check "the daemon counts both patches as subscribers" grep -qE '^main-status: .*subscribers 2( |$)' "$log"
check "the test ends by itself before its 15 s bound" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -q 'two-clients: timeout' '$log'"
problems=$(frontend_problems "$log" | grep -vc "^main-status: ")
check "both patches open and run in one Pd with no error ($problems problem lines)" test "$problems" -eq 0
check "the daemon is still running at the end" kill -0 "$daemon_pid"
exit "$failed"
