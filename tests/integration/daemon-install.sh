#!/usr/bin/env bash
# make install with PREFIX and DESTDIR: the daemon, its man page and systemd
# unit, the externals, patches and data land below DESTDIR/PREFIX, and the
# installed daemon answers --help. Prints "ok NAME" / "not ok NAME".
set -u
cd "$(dirname "$0")/../.."
STAGE=tests/out/daemon-install
failures=0
. tests/integration/lib.bash

rm -rf "$STAGE"
timeout -s KILL 120 make -s install DESTDIR="$PWD/$STAGE" PREFIX=/opt/tp >"$STAGE.log" 2>&1
check "make install with DESTDIR and PREFIX succeeds" test $? -eq 0
root=$STAGE/opt/tp
check "the installed daemon runs" bash -c '"$1" serve --help >/dev/null' _ "$root/bin/timpanistd"
check "the man page is installed and formats" \
    bash -c 'man -l "$1" 2>/dev/null | grep -q "OSC MESSAGES IN"' _ "$root/share/man/man1/timpanistd.1"
unit=$root/lib/systemd/system/timpanistd.service
check "the systemd unit starts the installed daemon on its data" \
    grep -qx 'ExecStart=/opt/tp/bin/timpanistd serve --port 9000 --bind 127.0.0.1 --data /opt/tp/share/timpanist' "$unit"
check "the unit has no placeholder left" bash -c 'test -f "$1" && ! grep -q @PREFIX@ "$1"' _ "$unit"
check "the data directory is installed with the gesture database" \
    test -f "$root/share/timpanist/gestures/index.tsv"
externals=(pd-externals/*.pd_linux)
if [ -e "${externals[0]}" ]; then
    check "the Pd externals are installed" test -f "$root/lib/pd-externals/timpanist/$(basename "${externals[0]}")"
fi
if [ -d patches ]; then
    check "the patches are installed" test -d "$root/share/timpanist/patches"
fi
rm -rf "$STAGE"
[ "$failures" -eq 0 ]
