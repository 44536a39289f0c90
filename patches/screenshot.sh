#!/usr/bin/env bash
# screenshot.sh [OUT.png] — `make screenshot`: opens patches/timpanist.pd in Pd
# under a virtual X server (Xvfb) and writes a PNG of its window (ImageMagick
# `import`), by default out/timpanist.png. When server/timpanistd can serve,
# the daemon runs on a free port and plays data/scores/demo.score first, so
# that the panels show a performance (tip heights, impacts, level).
set -eu
cd "$(dirname "$0")/.."
. tests/pd/frontend/lib.bash
png=${1:-out/timpanist.png}
mkdir -p "$(dirname "$png")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ -z "${SCREENSHOT_INSIDE_X:-}" ]; then
    export SCREENSHOT_INSIDE_X=1
    exec xvfb-run -a -s "-screen 0 1280x800x24" "$0" "$png"
fi

daemon_port=$(frontend_free_udp_port)
listen_port=$(frontend_free_udp_port)
frontend_ports_patch "$work/ports.pd" "$daemon_port" "$listen_port"
# the helper patches' windows stay clear of the main patch's
sed -i '1s/.*/#N canvas 960 420 300 120 10;/' "$work/ports.pd"
# a patch that plays the demo score through the main patch's link, with DSP on
cat >"$work/play.pd" <<'PATCH'
#N canvas 960 600 300 120 10;
#X obj 10 10 loadbang;
#X obj 10 35 delay 1500;
#X msg 10 60 /score/load demo.score \, /tips 1 \, /score/play;
#X obj 10 85 s tp-to-daemon;
#X msg 120 35 \; pd dsp 1;
#X connect 0 0 1 0;
#X connect 1 0 2 0;
#X connect 2 0 3 0;
#X connect 0 0 4 0;
PATCH

daemon_pid=
if server/timpanistd serve --port "$daemon_port" --data data >"$work/daemon.log" 2>&1 &
then
    daemon_pid=$!
fi
"$PD" "${PD_FLAGS[@]}" -nrt -nosound -noprefs -open "$work/ports.pd" \
    -open patches/timpanist.pd -open "$work/play.pd" >"$work/pd.log" 2>&1 &
pd_pid=$!
# 12 s: the score has played 10 s (1.5 s after Pd starts), into its mp-mf
# section, so the tip plot is full and the meter reads a stroke
sleep "${SCREENSHOT_WAIT_S:-12}"
# the main patch's window (#N canvas 20 40 900 640 in timpanist.pd), below
# its menu bar
import -window root -crop 900x640+20+70 +repage "$png"
kill "$pd_pid" 2>/dev/null || true
[ -n "$daemon_pid" ] && kill "$daemon_pid" 2>/dev/null || true
wait 2>/dev/null || true
echo "wrote $png"
