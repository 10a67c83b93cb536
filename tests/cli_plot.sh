#!/bin/bash
# cli_plot.sh — `ofm plot` on Vicon's processed Default trial.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
case "$OFM" in /*) ;; *) OFM=$PWD/$OFM ;; esac
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
DEF=$SHARED/data/openofm/Default
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

"$OFM" plot >/dev/null 2>&1; check '[ $? -eq 2 ]'
"$OFM" plot --help | grep -q 'usage: ofm plot'; check '[ $? -eq 0 ]'
"$OFM" plot x.c3d 2>/dev/null; check '[ $? -eq 2 ]'                 # no -o
"$OFM" plot x.c3d -o f.svg --side Q 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" plot /nonexistent.c3d -o "$T/f.svg" 2>/dev/null; check '[ $? -eq 3 ]'

# ---- figures legible and unambiguous (trials from ofm demo, no shared data) ----
"$OFM" demo "$T/demo" --model 1.0 --cycles 1 >/dev/null; check '[ $? -eq 0 ]'
mkdir -p "$T/s1" "$T/s2"
cp "$T/demo/dynamic-v1.0.c3d" "$T/s1/walk.c3d"; cp "$T/demo/dynamic-v1.0.c3d" "$T/s2/walk.c3d"
"$OFM" plot "$T/s1/walk.c3d" --vs "$T/s2/walk.c3d" -o "$T/vs.svg"; check '[ $? -eq 0 ]'
# two files of the same name: the legend and the title say which is which
check 'grep -q ">Right s1/walk.c3d<" "$T/vs.svg" && grep -q ">Right s2/walk.c3d<" "$T/vs.svg"'
check 'grep -q ">s1/walk.c3d vs s2/walk.c3d<" "$T/vs.svg"'
"$OFM" plot "$T/s1/walk.c3d" --vs "$T/demo/dynamic-v1.0.c3d" -o "$T/vs2.svg"; check '[ $? -eq 0 ]'
check 'grep -q ">Left walk.c3d<" "$T/vs2.svg" && grep -q ">Left dynamic-v1.0.c3d<" "$T/vs2.svg"'
# every axis label of v1.0 marks its positive direction, HXFFA coronal too
check 'grep -q ">Int(+)/Ext rot<" "$T/vs.svg"'
/usr/bin/python3 - "$T/vs.svg" <<'PY' || fail=1
import re, sys
svg = open(sys.argv[1]).read()
width = float(re.search(r'<svg[^>]*width="([0-9.]+)', svg).group(1))
sizes = [float(s) for s in re.findall(r'<text[^>]*font-size="([0-9.]+)"', svg)]
assert sizes and width <= 1050, (width, len(sizes))
small = [s for s in sizes if s < 12]
assert not small, "text under 12 px at %g px width: %s" % (width, small[:5])
labels = re.findall(r'<text[^>]*rotate\(-90[^>]*>([^<]*)<', svg)
axis = [l for l in labels if " (" not in l]   # the row titles are "Tibia/Lab (TIBA)"
assert len(axis) == 15 and all("(+)" in l for l in axis), axis
PY

[ -f "$DEF/dynamic_processed.c3d" ] || { echo "shared data not found under $SHARED: skipped (set OFM_SHARED to the shared folder, or put it beside the checkout as ../shared)"; [ $fail -eq 0 ] && exit 77; exit 1; }
P=$DEF/dynamic_processed.c3d

"$OFM" plot "$P" -o "$T/f.pdf" 2>"$T/err"; check '[ $? -eq 2 ]'
check 'grep -q "svg or .png" "$T/err"'
# a raw trial has no OFM channels
"$OFM" plot "$DEF/dynamic.c3d" -o "$T/raw.svg" 2>/dev/null; check '[ $? -eq 5 ]'
check '[ ! -e "$T/raw.svg" ]'

"$OFM" plot "$P" -o "$T/both.svg"; check '[ $? -eq 0 ]'
# 5 rows x 3 planes x 2 sides, Vicon's curves have no gaps; no events -> frames
check '[ $(grep -c "<polyline" "$T/both.svg") -eq 30 ]'
check 'grep -q ">frame</text>" "$T/both.svg"'
for l in 'Dorsi(+)/Plantar' 'Sup(+)/Pro' 'Add(+)/Abd' 'Inv(+)/Eve' 'HXFFA coronal'; do
  check "grep -qF '$l' \"\$T/both.svg\""
done
check 'grep -q "<svg [^>]*width=\"[0-9]*\" height=\"[0-9]*\" viewBox=" "$T/both.svg"'
check '! grep -q "<style" "$T/both.svg"'
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$T/both.svg"
  check '[ $? -eq 0 ]'
fi

"$OFM" plot "$P" -o "$T/r.svg" --side R; check '[ $? -eq 0 ]'
check '[ $(grep -c "<polyline" "$T/r.svg") -eq 15 ]'
check '! grep -q "#d62728" "$T/r.svg"'        # left colour absent

"$OFM" plot "$P" -o "$T/vs.svg" --vs "$P"; check '[ $? -eq 0 ]'
check '[ $(grep -c "stroke-dasharray" "$T/vs.svg") -ge 30 ]'

"$OFM" plot "$P" -o "$T/v11.svg" --version 1.1; check '[ $? -eq 0 ]'
check 'grep -q "N/A (always 0 in v1.1)" "$T/v11.svg"'
check '! grep -q "N/A" "$T/both.svg"'

# the version is read from PROCESSING:OFMVersion of our own outputs
"$OFM" process --static "$DEF/static.c3d" --dynamic "$DEF/dynamic.c3d" -o "$T/o11.c3d" --version 1.1 2>/dev/null
if [ $? -eq 0 ]; then
  "$OFM" plot "$T/o11.c3d" -o "$T/o11.svg"; check '[ $? -eq 0 ]'
  check 'grep -q "N/A (always 0 in v1.1)" "$T/o11.svg"'
  "$OFM" plot "$T/o11.c3d" -o "$T/o11b.svg" --version 1.0; check '[ $? -eq 0 ]'
  check '! grep -q "N/A" "$T/o11b.svg"'
else
  echo "FAIL: ofm process --version 1.1"; fail=1
fi

if [ "${OFM_TARGET:-}" = windows ]; then
  # ofm.exe looks for rsvg-convert.exe on the Windows PATH, which has none
  # here. Wine can start the Linux rsvg-convert, but gives no process handle
  # (no wait, no exit status): ofm.exe must say it cannot run it, never take
  # that for success. /bin/true named rsvg-convert.exe stands in.
  echo "skipped on Windows: the PNG made by rsvg-convert (no rsvg-convert.exe here; the Linux one cannot be waited for under Wine)"
  mkdir "$T/fakebin" && ln -s /bin/true "$T/fakebin/rsvg-convert.exe"
  WINEPATH="Z:$(echo "$T/fakebin" | tr / '\\')" "$OFM" plot "$P" -o "$T/h.png" 2>"$T/err3"; rc=$?
  check '[ $rc -eq 3 ] && grep -q "cannot run .*rsvg-convert" "$T/err3" && [ ! -e "$T/h.png" ]'
  rm -rf "$T/fakebin"
  nopath=""
elif command -v rsvg-convert >/dev/null; then
  "$OFM" plot "$P" -o "$T/f.png"; check '[ $? -eq 0 ]'
  check '[ "$(head -c 8 "$T/f.png" | od -An -c | tr -d " ")" = "211PNG\r\n032\n" ]'
else
  echo "skipped: the PNG made by rsvg-convert (no rsvg-convert on PATH: Debian librsvg2-bin)"
fi
# PNG without rsvg-convert on PATH: clear usage error, no file (ofm.exe
# under Wine sees the Windows PATH, not this one)
[ "${OFM_TARGET:-}" = windows ] || nopath=/nonexistent
(cd "$T" && PATH=${nopath:-$PATH} "$OFM" plot "$P" -o "$T/g.png" 2>"$T/err2"); check '[ $? -eq 2 ]'
check 'grep -q "rsvg-convert" "$T/err2"'
check '[ ! -e "$T/g.png" ]'
check '[ -z "$(ls "$T" | grep tmp)" ]'          # no temporary files left


# never over an input: -o IN, -o OTHER with --vs, a link to the input
cp "$P" "$T/in.c3d"; cp "$P" "$T/vs.c3d"; chmod u+w "$T/in.c3d" "$T/vs.c3d"
"$OFM" plot "$T/in.c3d" -o "$T/in.c3d" 2>"$T/err"; check '[ $? -eq 2 ]'
check 'grep -q "refusing to write .*in.c3d: it is the same file as input" "$T/err"'
"$OFM" plot "$T/in.c3d" --vs "$T/vs.c3d" -o "$T/vs.c3d" 2>"$T/err"; check '[ $? -eq 2 ]'
check 'grep -q "same file as input .*vs.c3d" "$T/err"'
ln -s "$T/in.c3d" "$T/link.png"
"$OFM" plot "$T/in.c3d" -o "$T/link.png" 2>/dev/null; check '[ $? -eq 2 ]'
check 'cmp -s "$T/in.c3d" "$P" && cmp -s "$T/vs.c3d" "$P"'

exit $fail
