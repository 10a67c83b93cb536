#!/bin/bash
# cli_c3d.sh — `ofm c3d info/export/copy` on a shared sample file.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
IN=$SHARED/data/openofm/Default/dynamic.c3d
INT=$SHARED/data/c3d/c3d.org/sample_01/Eb015pi.c3d

# usage errors work without data
"$OFM" c3d >/dev/null 2>&1; check '[ $? -eq 2 ]'
"$OFM" c3d --help | grep -q 'ofm c3d export'; check '[ $? -eq 0 ]'
"$OFM" c3d info --help | grep -q 'usage'; check '[ $? -eq 0 ]'
"$OFM" c3d frobnicate x 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" c3d info /nonexistent/x.c3d 2>/dev/null; check '[ $? -eq 3 ]'

T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

# a small file made here: labels "A", "A", "", "B"; 2 frames; sample 1 of
# frame 2 invalid. Column names must be unique: A, A_2, POINT3, B.
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 - "$T/dup.c3d" <<'PY'
import struct, sys
labels = [b"A", b"A", b"", b"B"]
def rec(nl, gid, name, body):
    return bytes([nl & 0xff, gid & 0xff]) + name + struct.pack("<h", 2 + len(body)) + body
p = bytearray(b"\x01\x50\x01\x54")
p += rec(5, -1, b"POINT", b"\x00")
p += rec(4, 1, b"USED", b"\x02\x00" + struct.pack("<h", 4) + b"\x00")
p += rec(5, 1, b"SCALE", b"\x04\x00" + struct.pack("<f", -1.0) + b"\x00")
p += rec(6, 1, b"LABELS", b"\xff\x02\x04\x04" + b"".join(l.ljust(4) for l in labels) + b"\x00")
p += bytes(512 - len(p))
h = bytearray(512)
h[0], h[1] = 2, 0x50
struct.pack_into("<HHHHHfHHf", h, 2, 4, 0, 7, 8, 0, -1.0, 3, 0, 50.0)
d = b""
for f in range(2):
    for i in range(4):
        bad = f == 1 and i == 1
        d += struct.pack("<4f", 0.0 if bad else 10 * f + i + 0.5, -1.25, 1e6 + i, -1.0 if bad else 0.0)
open(sys.argv[1], "wb").write(bytes(h) + bytes(p) + d + bytes(512 - len(d)))
PY
  "$OFM" c3d export "$T/dup.c3d" -o "$T/dup.csv"; check '[ $? -eq 0 ]'
  check '[ "$(head -1 "$T/dup.csv")" = "frame,A_X,A_Y,A_Z,A_2_X,A_2_Y,A_2_Z,POINT3_X,POINT3_Y,POINT3_Z,B_X,B_Y,B_Z" ]'
  check '[ "$(sed -n 2p "$T/dup.csv")" = "7,0.5,-1.25,1000000,1.5,-1.25,1000001,2.5,-1.25,1000002,3.5,-1.25,1000003" ]'
  check '[ "$(sed -n 3p "$T/dup.csv")" = "8,10.5,-1.25,1000000,,,,12.5,-1.25,1000002,13.5,-1.25,1000003" ]'
fi

[ -f "$IN" ] || { echo "shared data not found under $SHARED: skipped (set OFM_SHARED to the shared folder, or put it beside the checkout as ../shared)"; [ $fail -eq 0 ] && exit 77; exit 1; }

# not a C3D file: format error with one line
head -c 1000 /dev/zero > "$T/zero.c3d"
"$OFM" c3d info "$T/zero.c3d" 2>"$T/err"; check '[ $? -eq 4 ]'
check '[ $(wc -l < "$T/err") -eq 1 ]'

"$OFM" c3d info "$IN" > "$T/info.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^points: *37, units mm$" "$T/info.txt"'
check 'grep -q "^frames: *205 (first 191, last 395)$" "$T/info.txt"'
check 'grep -q "RHEE" "$T/info.txt"'
check 'grep -q "PROCESSING:.*MarkerDiameter" "$T/info.txt"'

"$OFM" c3d info "$IN" --json > "$T/info.json"; check '[ $? -eq 0 ]'
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 - "$T/info.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
assert d["points"] == 37 and d["frames"] == 205 and d["first_frame"] == 191, d
assert d["processor"] == "Intel" and d["data_format"] == "float" and d["units"] == "mm"
assert "RHEE" in d["labels"] and "MarkerDiameter" in d["groups"]["PROCESSING"]
PY
fi

"$OFM" c3d export "$IN" -o "$T/out.csv"; check '[ $? -eq 0 ]'
check '[ "$(head -1 "$T/out.csv" | cut -d, -f1-4)" = "frame,LASI_X,LASI_Y,LASI_Z" ]'
check '[ $(wc -l < "$T/out.csv") -eq 206 ]'
check '[ "$(sed -n 2p "$T/out.csv" | cut -d, -f1)" = "191" ]'
# the empty label-less "*36" is kept; every header name is unique
check '[ $(head -1 "$T/out.csv" | tr , "\n" | sort | uniq -d | wc -l) -eq 0 ]'
check '[ $(ls "$T" | grep -c tmp) -eq 0 ]'
# values: decode frame 293 (row 104) of the file by hand and compare
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 - "$IN" "$T/out.csv" <<'PY' || fail=1
import struct, sys
b = open(sys.argv[1], "rb").read()
rows = open(sys.argv[2]).read().splitlines()
npts, = struct.unpack_from("<H", b, 2)
dstart, = struct.unpack_from("<H", b, 16)
row = rows[103].split(",")
assert row[0] == "293", row[0]
f = 293 - 191
checked = 0
for p in range(npts):
    x, y, z, w = struct.unpack_from("<4f", b, (dstart - 1) * 512 + (f * npts + p) * 16)
    cells = row[1 + 3 * p: 4 + 3 * p]
    if w < 0 or str(w) == "-0.0":
        assert cells == ["", "", ""], (p, cells)
    else:
        got = [struct.unpack("<f", struct.pack("<f", float(v)))[0] for v in cells]
        assert got == [x, y, z], (p, got, (x, y, z))
        checked += 1
assert checked > 20, checked
PY
fi

# integer file: values are multiples of POINT:SCALE, invalid samples empty
"$OFM" c3d export "$INT" -o "$T/int.csv"; check '[ $? -eq 0 ]'
check '[ $(wc -l < "$T/int.csv") -eq 451 ]'
check 'grep -q ",,," "$T/int.csv"'

# copy: the result reads back with the same points and frames
"$OFM" c3d copy "$IN" "$T/copy.c3d"; check '[ $? -eq 0 ]'
"$OFM" c3d export "$T/copy.c3d" -o "$T/copy.csv"; check '[ $? -eq 0 ]'
check 'cmp -s "$T/out.csv" "$T/copy.csv"'
"$OFM" c3d copy "$INT" "$T/int2.c3d"; check '[ $? -eq 0 ]'
"$OFM" c3d export "$T/int2.c3d" -o "$T/int2.csv"
check 'cmp -s "$T/int.csv" "$T/int2.csv"'
# refuse to overwrite the input, also through another name
ln -s "$T/copy.c3d" "$T/alias.c3d"
"$OFM" c3d copy "$T/copy.c3d" "$T/alias.c3d" 2>/dev/null; check '[ $? -eq 2 ]'
check 'cmp -s "$T/copy.c3d" "$T/alias.c3d"'
# export refuses its input as output too (by name and through the link),
# and leaves it byte for byte as it was
cp "$T/copy.c3d" "$T/keep.c3d"
"$OFM" c3d export "$T/copy.c3d" -o "$T/copy.c3d" 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" c3d export "$T/alias.c3d" -o "$T/copy.c3d" 2>/dev/null; check '[ $? -eq 2 ]'
check 'cmp -s "$T/copy.c3d" "$T/keep.c3d"'
exit $fail
