#!/usr/bin/env bash
# frontend-client.sh — the front end's OSC link, mapping and synthesis without
# the daemon: liblo's oscdump stands in for timpanistd's port and records what
# tp-client sends; oscsend plays the daemon's replies (/pong, /impact, /error)
# to tp-client's listening port. The test patch is tests/pd/frontend/stroke-test.pd.
# Prints "ok NAME" / "not ok NAME" per check; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-client
mkdir -p "$out"
rm -f tests/out/frontend-stroke.wav

frontend_ports "$out" frontend-client

timeout 20 oscdump -L "$daemon_port" >"$out/sent.txt" 2>&1 &
dump_pid=$!
sleep 0.3
timeout 20 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
    -open "$out/ports.pd" -open tests/pd/frontend/stroke-test.pd >"$out/pd.log" 2>&1 &
pd_pid=$!
# the daemon's side: answer, then one impact and one error
sleep 1
oscsend localhost "$listen_port" /pong
sleep 0.5
oscsend localhost "$listen_port" /error s "/hit: test error"
oscsend localhost "$listen_port" /impact sffffffiif right 0.1 0.02 0.667 0.2 4.0 60.0 0 1 150.0
wait "$pd_pid"
pd_status=$?
sleep 0.2
kill "$dump_pid" 2>/dev/null
wait "$dump_pid" 2>/dev/null

failed=0
sent=$out/sent.txt
log=$out/pd.log
check "tp-client pings the daemon" grep -qE '/ping $' "$sent"
check "tp-client subscribes its listening port once the daemon answers" \
    grep -qE "/subscribe i $listen_port\$" "$sent"
check "tp-client sends /hit with four strings" \
    grep -qE '/hit ssss "right" "legato" "one_third" "mf"' "$sent"
check "tp-client sends /tempo as a float" grep -qE '/tempo f 90\.0+' "$sent"
check "tp-client sends /tips and /score/loop as integers" \
    bash -c "grep -qE '/tips i 0' '$sent' && grep -qE '/score/loop i 0' '$sent'"
check "tp-client puts out the daemon's /impact as a list" \
    grep -qE '^from-daemon: impact right 0\.1 0\.02 0\.667 0\.2 4 60 0 1 150$' "$log"
check "tp-client shows and prints the daemon's /error" grep -qE '^timpanistd: /hit:.*test' "$log"
check "tp-mapping maps the impact one-to-one to a strike, with its drum and pitch" \
    grep -qE '^mapped: strike 0\.667 0\.2 4 60 1 150$' "$log"
peak=$(sed -nE 's/^peak: ([-0-9.e]+).*/\1/p' "$log" | head -n 1)
check "the strike renders non-silent audio through [membrane~] (peak ${peak:-none})" \
    awk -v p="${peak:-0}" 'BEGIN { exit !(p > 0.001) }'
check "the recording is written as a WAV file" test -s tests/out/frontend-stroke.wav
check "the test patch ends by itself with no timeout" \
    bash -c "[ $pd_status -eq 0 ] && ! grep -q 'stroke-test: timeout' '$log'"
check "no object fails to be created" bash -c "! grep -q \"couldn't create\" '$log'"
exit "$failed"
