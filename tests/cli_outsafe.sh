#!/bin/bash
# cli_outsafe.sh — outputs never replace what they must not, temporaries
# are exclusive, and a signal during a long write leaves nothing behind.
#   - an output naming a FIFO, a device node, a socket, a folder, or a
#     symlink to one of them is refused with a message naming it, and the
#     node is still there afterwards (as root also -o /dev/null);
#   - symlinks planted at every temporary name the old writers used are
#     never followed (the file they point to is unchanged);
#   - SIGINT/SIGTERM during a long `c3d export` ends it at once, removes
#     its temporary file and leaves the old output untouched.
# OFM_CLI is the program (a wrapper that runs ofm.exe under Wine works too
# for the parts marked portable; the rest needs POSIX nodes).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

# A C3D made here (no shared data needed): NP points, NF frames.
make_c3d() { # out np nf
  /usr/bin/python3 - "$@" <<'PY'
import struct, sys
out, np_, nf = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def rec(nl, gid, name, body):
    return bytes([nl & 0xff, gid & 0xff]) + name + struct.pack("<h", 2 + len(body)) + body
labels = [("M%d" % i).encode().ljust(4) for i in range(np_)]
p = bytearray(b"\x01\x50\x00\x54")
p += rec(5, -1, b"POINT", b"\x00")
p += rec(4, 1, b"USED", b"\x02\x00" + struct.pack("<h", np_) + b"\x00")
p += rec(5, 1, b"SCALE", b"\x04\x00" + struct.pack("<f", -1.0) + b"\x00")
p += rec(6, 1, b"LABELS", b"\xff\x02\x04" + bytes([np_]) + b"".join(labels) + b"\x00")
nblk = (len(p) + 511) // 512
p[2] = nblk
p += bytes(nblk * 512 - len(p))
h = bytearray(512)
h[0], h[1] = 2, 0x50
struct.pack_into("<HHHHHfHHf", h, 2, np_, 0, 1, nf, 0, -1.0, 2 + nblk, 0, 100.0)
frame = b"".join(struct.pack("<4f", 100.0 + i, -2.5, 900.125, 0.0) for i in range(np_))
with open(out, "wb") as f:
    f.write(bytes(h) + bytes(p))
    chunk = frame * 1000
    for k in range(nf // 1000):
        f.write(chunk)
    f.write(frame * (nf % 1000))
    f.write(bytes((-f.tell()) % 512))
PY
}

[ -x /usr/bin/python3 ] || { echo "skipped: needs /usr/bin/python3"; exit 77; }
make_c3d "$T/small.c3d" 3 10
"$OFM" c3d export "$T/small.c3d" -o "$T/ok.csv"; check '[ $? -eq 0 ] && [ -s "$T/ok.csv" ]'
check '[ -z "$(ls "$T" | grep tmp)" ]'

# ---- non-regular targets are refused, never replaced ----------------------
# refused(CMD...): exit 2, one line naming the target, node unchanged
mkfifo "$T/fifo"
for cmd in "c3d export $T/small.c3d -o $T/fifo" "c3d copy $T/small.c3d $T/fifo"; do
  timeout 10 "$OFM" $cmd >/dev/null 2>"$T/err"; rc=$?
  check '[ $rc -eq 2 ]'
  check 'grep -q "$T/fifo" "$T/err" && grep -q "not a regular file" "$T/err"'
  check '[ -p "$T/fifo" ]'
done
ln -s "$T/fifo" "$T/link-to-fifo"
timeout 10 "$OFM" c3d export "$T/small.c3d" -o "$T/link-to-fifo" 2>"$T/err"
check '[ $? -eq 2 ] && [ -L "$T/link-to-fifo" ] && [ -p "$T/fifo" ]'
# a socket
/usr/bin/python3 -c 'import socket,sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' "$T/sock"
if [ -S "$T/sock" ] && [ "${OFM_TARGET:-}" = windows ]; then
  # a Unix socket is no Windows file: Wine cannot examine it (exit 3, "cannot
  # examine"); refused all the same, the socket left alone
  echo "skipped on Windows: exit 2 for a socket (Wine cannot examine one: exit 3)"
  "$OFM" c3d copy "$T/small.c3d" "$T/sock" 2>"$T/err"
  check '[ $? -eq 3 ] && [ -S "$T/sock" ] && grep -q "$T/sock" "$T/err"'
elif [ -S "$T/sock" ]; then
  "$OFM" c3d copy "$T/small.c3d" "$T/sock" 2>"$T/err"
  check '[ $? -eq 2 ] && [ -S "$T/sock" ] && grep -q "$T/sock" "$T/err"'
fi
# a folder
mkdir "$T/adir"
"$OFM" c3d export "$T/small.c3d" -o "$T/adir" 2>"$T/err"
check '[ $? -ne 0 ] && [ -d "$T/adir" ] && grep -q "folder" "$T/err"'
# the model commands and demo, with a shared-data-free demo trial
"$OFM" demo "$T/demo" >/dev/null 2>&1; check '[ $? -eq 0 ]'
S=$T/demo/static.c3d D=$T/demo/dynamic.c3d
if [ -f "$S" ]; then
  timeout 20 "$OFM" process --static "$S" --dynamic "$D" -o "$T/fifo" 2>"$T/err"
  check '[ $? -eq 2 ] && [ -p "$T/fifo" ]'
  timeout 20 "$OFM" process --static "$S" --dynamic "$D" -o "$T/p.c3d" --csv "$T/fifo" 2>"$T/err"
  check '[ $? -eq 2 ] && [ -p "$T/fifo" ] && [ ! -e "$T/p.c3d" ]'
  timeout 20 "$OFM" static "$S" -o "$T/fifo" 2>"$T/err"
  check '[ $? -eq 2 ] && [ -p "$T/fifo" ]'
  timeout 20 "$OFM" plot "$T/demo/dynamic-v1.0.c3d" -o "$T/fifo.svg" 2>/dev/null
  mkfifo "$T/f.svg"
  timeout 20 "$OFM" plot "$T/demo/dynamic-v1.0.c3d" -o "$T/f.svg" 2>"$T/err"
  check '[ $? -ne 0 ] && [ -p "$T/f.svg" ]'
fi
# device nodes, as root: a private copy of /dev/null first (same kind of
# node), then /dev/null itself only if the copy was safe
if [ "$(id -u)" = 0 ] && mknod "$T/null" c 1 3 2>/dev/null; then
  "$OFM" c3d export "$T/small.c3d" -o "$T/null" 2>"$T/err"
  check '[ $? -eq 2 ] && [ -c "$T/null" ]'
  if [ -c "$T/null" ]; then
    "$OFM" c3d export "$T/small.c3d" -o /dev/null 2>"$T/err"
    check '[ $? -eq 2 ] && [ -c /dev/null ] && grep -q /dev/null "$T/err"'
    "$OFM" c3d copy "$T/small.c3d" /dev/null 2>/dev/null
    check '[ -c /dev/null ]'
    if [ -f "$S" ]; then
      "$OFM" process --static "$S" --dynamic "$D" -o /dev/null 2>/dev/null
      check '[ -c /dev/null ]'
    fi
  fi
else
  echo "note: not root (or no mknod): device-node cases skipped"
fi

# ---- planted symlinks at temporary names are never followed ----------------
echo "precious" > "$T/victim"
mkdir "$T/farm"
for n in out.csv.tmp out.csv.tmp.XXXXXX imposed.csv.tmp; do
  ln -s "$T/victim" "$T/farm/$n"
done
for i in $(seq 0 99); do ln -s "$T/victim" "$T/farm/out.csv.tmp$i"; ln -s "$T/victim" "$T/farm/out.c3d.tmp$i"; done
for p in $(seq $$ $(( $$ + 200 ))); do
  ln -s "$T/victim" "$T/farm/fig.svg.tmp$p.svg"; ln -s "$T/victim" "$T/farm/fig.svg.tmp$p.png"
done
nlinks=$(find "$T/farm" -type l | wc -l)
"$OFM" c3d export "$T/small.c3d" -o "$T/farm/out.csv"; check '[ $? -eq 0 ] && [ -f "$T/farm/out.csv" ] && [ ! -L "$T/farm/out.csv" ]'
"$OFM" c3d copy "$T/small.c3d" "$T/farm/out.c3d"; check '[ $? -eq 0 ]'
if [ -f "$S" ]; then
  "$OFM" plot "$T/demo/dynamic-v1.0.c3d" -o "$T/farm/fig.svg" 2>/dev/null; check '[ $? -eq 0 ]'
  mkdir "$T/farm/d"; ln -s "$T/victim" "$T/farm/d/imposed.csv.tmp"
  "$OFM" demo "$T/farm/d" --force >/dev/null 2>&1; check '[ -f "$T/farm/d/imposed.csv" ]'
  nlinks=$((nlinks + 1))
fi
check '[ "$(cat "$T/victim")" = precious ]'
check '[ "$(find "$T/farm" -type l | wc -l)" -eq $nlinks ]'
check '[ -z "$(find "$T/farm" -name "*.tmp-*")" ]'

# ---- a signal during a long write ------------------------------------------
# 50 points x 60000 frames (48 MB): the export takes seconds, so the signal
# lands while the temporary file is being written.
make_c3d "$T/big.c3d" 50 60000
# Windows has no signals: Ctrl-C (and Ctrl-Break, console close) reach a
# console program as events. Under Wine, ^C typed on the terminal (script(1)
# gives one; Wine's console turns it into CTRL_C_EVENT) is the user's Ctrl-C.
sigs="INT TERM"
if [ "${OFM_TARGET:-}" = windows ]; then
  sigs=""
  echo "skipped on Windows: SIGINT/SIGTERM by kill (no signals there; Ctrl-C on the console instead)"
  if command -v script >/dev/null 2>&1; then
    echo old > "$T/big.csv"
    ( for i in $(seq 1 1000); do   # up to 10 s for the temporary file
        ls "$T" | grep -q '^big\.csv\.tmp' && break; sleep 0.01
      done
      ls "$T" | grep -q '^big\.csv\.tmp' && echo seen > "$T/seen"
      date +%s%N > "$T/t0"; printf '\003'
      for i in $(seq 1 1000); do grep -q 'exit=' "$T/cc.txt" 2>/dev/null && break; sleep 0.01; done
    # script(1) runs the command with $SHELL (or /bin/sh): it must be bash,
    # which waits for the program and prints its status; dash gets the same
    # ^C (one process group) and ends at once, before the echo
    ) | SHELL=$BASH timeout 60 script -qec "'$OFM' c3d export '$T/big.c3d' -o '$T/big.csv'; echo exit=\$?" /dev/null > "$T/cc.txt"
    ms=$(( ($(date +%s%N) - $(cat "$T/t0")) / 1000000 ))
    rc=$(tr -d '\r' < "$T/cc.txt" | sed 's/\x1b\[[?0-9;]*[a-zA-Z]//g' | sed -n 's/.*exit=\([0-9]*\).*/\1/p')
    check '[ -f "$T/seen" ]'
    # STATUS_CONTROL_C_EXIT (0xC000013A): the shell sees its low byte, 58
    check '[ "$rc" = 58 ]'
    check '[ "$(cat "$T/big.csv")" = old ]'
    check '[ -z "$(ls "$T" | grep "^big\.csv\.tmp")" ]'
    echo "Ctrl-C on the console: exit $rc, within ${ms} ms"
  else
    echo "skipped: Ctrl-C on the console (needs script(1), util-linux)"
  fi
fi
for sig in $sigs; do
  echo old > "$T/big.csv"
  # (a background job of a script starts with SIGINT ignored: undo that)
  /usr/bin/python3 -c 'import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execvp(sys.argv[1], sys.argv[1:])' "$OFM" c3d export "$T/big.c3d" -o "$T/big.csv" & pid=$!
  seen=0
  for i in $(seq 1 500); do  # up to 5 s for the temporary file to appear
    if ls "$T" | grep -q '^big\.csv\.tmp'; then seen=1; break; fi
    sleep 0.01
  done
  check '[ $seen -eq 1 ]'
  t0=$(date +%s%N)
  kill -$sig $pid
  wait $pid; rc=$?
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  # killed by the signal (128 + number), promptly, nothing left behind
  check '[ $rc -gt 128 ]'
  check '[ "$(cat "$T/big.csv")" = old ]'
  check '[ -z "$(ls "$T" | grep "^big\.csv\.tmp")" ]'
  echo "SIG$sig: exit $rc, ${ms} ms after the signal"
done
# and uninterrupted it completes
"$OFM" c3d export "$T/big.c3d" -o "$T/big.csv"; check '[ $? -eq 0 ] && [ "$(wc -l < "$T/big.csv")" -eq 60001 ]'

exit $fail
