#!/bin/bash
# cli_json.sh — every --json output parses (json.load) whatever the bytes of
# the file names it carries: a Latin-1 folder name (not UTF-8), valid UTF-8,
# quotes, backslashes and control characters (src/util/text.h,
# ofm_json_string). Trials from `ofm demo`: no shared data needed.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
PY=/usr/bin/python3
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-json.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
# parses FILE WANT: FILE is JSON and its text holds the string WANT (Python
# literal, compared after decoding)
parses() {
    if $PY - "$1" "$2" <<'PY'; then ok; else bad "$1: not JSON, or lacks $2"; head -c 600 "$1" >&2; fi
import json, sys
d = json.load(open(sys.argv[1], "rb"))
want = eval(sys.argv[2])
def strings(x):
    if isinstance(x, dict):
        for k, v in x.items():
            yield k; yield from strings(v)
    elif isinstance(x, list):
        for v in x: yield from strings(v)
    elif isinstance(x, str):
        yield x
assert any(want in s for s in strings(d)), (want, d)
PY
}

"$OFM" demo d --model 1.0 --cycles 1 >/dev/null || bad "demo"
# names: Latin-1 e-acute (one byte 0xe9, invalid UTF-8), UTF-8 e-acute,
# a quote, a backslash, a tab
lat=$(printf 'caf\351')
utf=$(printf 'caf\303\251')
odd=$(printf 'q"b\\\\t\tx')
# On Windows a file name is UTF-16: no name is invalid UTF-8 (Wine turns
# the Latin-1 byte into U+FFFD), and '"' and control characters are not
# allowed in names. There the UTF-8 name stands in for both.
if [ "${OFM_TARGET:-}" = windows ]; then
    echo "skipped on Windows: the Latin-1 and the quote/backslash/tab names (not possible in Windows names; the UTF-8 name is checked)"
    lat=$utf odd=""
fi
names=("$lat" "$utf"); [ -n "$odd" ] && names+=("$odd")
for n in "${names[@]}"; do
    mkdir -p "$n" && cp d/dynamic-v1.0.c3d "$n/w.c3d" && cp d/static.c3d d/dynamic.c3d "$n/"
done
"$OFM" c3d info --json "$lat/w.c3d" >info-lat.json;  parses info-lat.json "'caf\u00e9/w.c3d'"
"$OFM" c3d info --json "$utf/w.c3d" >info-utf.json;  parses info-utf.json "'caf\u00e9/w.c3d'"
if [ -n "$odd" ]; then
"$OFM" c3d info --json "$odd/w.c3d" >info-odd.json;  parses info-odd.json "'q\"b\\\\\\\\t\tx/w.c3d'"
fi
"$OFM" compare --json "$lat/w.c3d" "$utf/w.c3d" >cmp.json; parses cmp.json "'caf\u00e9/w.c3d'"
# validate: the Latin-1 subject fails (no Vicon reference); its name and its
# error are in the JSON
"$OFM" validate --json "$lat" >val.json 2>/dev/null; [ $? -eq 3 ] && ok || bad "validate exit"
parses val.json "'caf\u00e9'"
mkdir -p tree && ln -s "$T/$lat" "tree/$lat" && { [ -z "$odd" ] || ln -s "$T/$odd" "tree/$odd"; }
"$OFM" validate --json tree >val2.json 2>/dev/null
parses val2.json "'dynamic_processed.c3d: missing'"
if "$OFM" events --help >/dev/null 2>&1; then
    "$OFM" events --json "$lat/w.c3d" >ev.json 2>/dev/null && parses ev.json "'Foot Strike'" || true
fi

echo "cli_json: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
