#!/bin/bash
# cli_harden.sh — `ofm batch` loses nothing silently, and the command line
# on the file-system objects only a POSIX system makes (links, control
# characters in names, a folder that can be listed but not entered):
#   - a tree deeper than batch's 64 folders, a link to nothing, a folder
#     that can be listed but not entered: each a failure, counted, exit 1;
#   - a --report that fails is counted in the summary line;
#   - progress and summary lines show ESC and newlines in file names
#     escaped (\x1b, \x0a), never raw;
#   - `ofm cycles` refuses one trial given twice through a link.
# The sessions are the synthetic demo's (no shared data needed).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
T=$(mktemp -d); trap 'chmod -R u+rwx "$T" 2>/dev/null; rm -rf "$T"' EXIT
RUN_DIR=$T
win=""
[ "${OFM_TARGET:-}" = windows ] && win=1

"$OFM" demo "$T/demo" --model 1.0 --cycles 1 >/dev/null 2>&1 || { bad "ofm demo"; exit 1; }
D=$T/demo
session() { # FOLDER: a session (static + one walking trial)
    mkdir -p "$1" && cp "$D/static.c3d" "$1/static.c3d" && cp "$D/dynamic.c3d" "$1/walk.c3d"
}

# ---- a tree deeper than the limit: the part not searched is a failure
R=$T/deep
session "$R/s1"
deep=$R
for _ in $(seq 70); do deep=$deep/d; done
if [ -n "$win" ]; then
  echo "skipped on Windows: a 70-folder path (longer than MAX_PATH)"
else
  session "$deep"
  run 1 "$OFM" batch "$R" -q
  has "$T/out" "failed 1 (1 before processing)" "the summary"
  has "$T/out" "not searched: deeper than 64 folders" "the summary"
  has "$T/out" "processed 1," "the summary"
fi

# ---- a link to nothing, named as a trial: a failure, not a silent skip
if [ -n "$win" ]; then
  echo "skipped on Windows: a dangling Unix symlink (Wine does not list it)"
else
  R=$T/broken
  session "$R/s"
  ln -s "$T/nowhere.c3d" "$R/s/gone.c3d"
  run 1 "$OFM" batch "$R" -q
  has "$T/out" "processed 1, skipped 0, failed 1 (1 before processing)" "the summary"
  has "$T/out" "gone.c3d: cannot examine: a link to nothing" "the summary"
fi

# ---- a folder that can be listed but not entered (r--): its entries
# cannot be examined; as root, run as nobody (root enters any folder)
as_user=""
if [ -n "$win" ]; then
  echo "skipped on Windows: POSIX permissions"
elif [ "$(id -u)" -eq 0 ]; then
  command -v setpriv >/dev/null 2>&1 && as_user="setpriv --reuid=65534 --regid=65534 --clear-groups"
  [ -z "$as_user" ] && echo "skipped: a folder listed but not entered (as root, and no setpriv to run as nobody)"
fi
if [ -z "$win" ] && { [ -n "$as_user" ] || [ "$(id -u)" -ne 0 ]; }; then
  R=$T/locked
  session "$R/ok"
  session "$R/shut/s"
  chmod -R a+rX "$T"
  chmod 644 "$R/shut"          # listed, not entered
  # shellcheck disable=SC2086
  run 1 $as_user "$OFM" batch "$R" -n
  has "$T/out" "shut/s: cannot examine:" "the plan"
  has "$T/out" "dry run: 1 session(s), 1 trial(s) to process, 1 not processed" "the plan"
  chmod 755 "$R/shut"
fi

# ---- a failed --report: counted in the summary line
R=$T/report
session "$R/s"
mkdir "$R/s/report.html"       # the report cannot be written there
run 1 "$OFM" batch "$R" -q --report
has "$T/out" "processed 1, skipped 0, failed 0, reports 0 (1 failed) in" "the summary"
has "$T/out" "  failed  report $R/s/report.html" "the summary"
rmdir "$R/s/report.html"
run 0 "$OFM" batch "$R" -q --report -u
has "$T/out" ", reports 1 in" "the summary"

# ---- ESC and newlines in file names: escaped on the progress and summary lines
if [ -n "$win" ]; then
  echo "skipped on Windows: control characters in file names"
else
  R=$T/names
  session "$R/s"
  cp "$D/dynamic.c3d" "$R/s/$(printf 'w\033]0;owned\007.c3d')"
  cp "$D/dynamic.c3d" "$R/s/$(printf 'w\nx.c3d')"
  ln -s "$T/nowhere" "$R/s/$(printf 'gone\033[2J.c3d')"
  run 1 "$OFM" batch "$R" -j 1
  cat "$T/out" "$T/err" > "$T/all"
  if grep -q "$(printf '\033')" "$T/all"; then bad "a raw ESC on the progress or summary lines"; else ok; fi
  if grep -q '^x\.c3d' "$T/all"; then bad "a file name split a line"; else ok; fi
  has "$T/all" 'w\x1b]0;owned\x07.c3d: ok' "the progress lines"
  has "$T/all" 'w\x0ax.c3d: ok' "the progress lines"
  has "$T/out" 'gone\x1b[2J.c3d: cannot examine' "the summary"
fi

# ---- one trial twice through a link: refused (counted never twice)
if [ -n "$win" ]; then
  echo "skipped on Windows: Unix symlinks"
else
  "$OFM" process --static "$D/static.c3d" --dynamic "$D/dynamic.c3d" -o "$T/p.c3d" >/dev/null 2>&1
  ln -s "$T/p.c3d" "$T/link.c3d"
  run 2 "$OFM" cycles "$T/p.c3d" "$T/link.c3d" -o "$T/c.csv"
  has "$T/err" "given twice"
  absent "$T/c.csv"
fi

echo "cli_harden: $checks checks, $failed failed"
[ "$fail" -eq 0 ] && [ "$failed" -eq 0 ]
