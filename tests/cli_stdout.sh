#!/bin/bash
# cli_stdout.sh — a command whose standard output cannot be written exits 3
# with one line saying so (it exited 0: `ofm validate --json > /dev/full`).
# Every command's --help, and the commands that print results: compare,
# validate --json, batch, demo, c3d info / export -o -, plot's listing.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
SRC=${OFM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
SHARED=${OFM_SHARED:-$SRC/../shared}
if [ ! -w /dev/full ]; then
    echo "cli_stdout: no /dev/full on this system: skipped"
    exit 77
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-stdout.XXXXXX")
trap 'rm -rf "$T"' EXIT

# full CMD...: exit 3 on /dev/full with the one-line reason; the same
# command exits 0 to /dev/null (so 3 is the write error, not the command).
full() {
    "$@" >/dev/null 2>"$T/err0"; local rc0=$?
    "$@" >/dev/full 2>"$T/err"; local rc=$?
    if [ "$rc0" -ne 0 ]; then
        bad "exit $rc0 to /dev/null: $*"; head -3 "$T/err0" >&2; return
    fi
    [ "$rc" -eq 3 ] && ok || bad "exit $rc (wanted 3) to /dev/full: $*"
    grep -q "error writing to standard output" "$T/err" && ok ||
        { bad "no write error message: $*"; head -3 "$T/err" >&2; }
}

full "$OFM" --help
full "$OFM" --version
for c in static dynamic process demo validate compare plot batch events \
         cycles norms report c3d; do
    full "$OFM" "$c" --help
done

# a synthetic lab (also the demo's own summary)
full "$OFM" demo "$T/demo"
full "$OFM" compare "$T/demo/dynamic-v1.0.c3d" "$T/demo/dynamic-v1.1.c3d"
full "$OFM" compare "$T/demo/dynamic-v1.0.c3d" "$T/demo/dynamic-v1.1.c3d" --json
full "$OFM" c3d info "$T/demo/dynamic.c3d"
full "$OFM" c3d info "$T/demo/dynamic.c3d" --json
full "$OFM" c3d export "$T/demo/dynamic.c3d" -o -
mkdir -p "$T/lab/s1"
cp "$T/demo/static.c3d" "$T/lab/s1/static.c3d"
cp "$T/demo/dynamic.c3d" "$T/lab/s1/walk.c3d"
full "$OFM" batch "$T/lab" --out "$T/out"
# a failing command keeps its own exit status
echo "not a c3d" >"$T/text.c3d"
"$OFM" compare "$T/text.c3d" "$T/demo/dynamic.c3d" >/dev/full 2>/dev/null
rc=$?; [ "$rc" -eq 4 ] && ok || bad "compare of a text file: exit $rc, wanted 4"

D=$SHARED/data/openofm/Default
if [ -f "$D/static.c3d" ]; then
    mkdir -p "$T/val" && ln -s "$D" "$T/val/Default"
    full "$OFM" validate "$T/val" --json
    full "$OFM" validate "$T/val"
else
    echo "cli_stdout: no shared data ($D): validate skipped" >&2
fi

echo "cli_stdout: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
