#!/bin/bash
# cli_c3d_limits.sh — `ofm c3d info/export/copy` on the hostile files that
# tests/test_c3d_limits.c builds (--write DIR): each must finish at once with
# exit 0 and the right output, or be refused with one line naming the file;
# nothing else is left behind. Needs no shared data.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
MAKE=${OFM_BUILD_DIR:-./build}/tests/test_c3d_limits
[ -x "$MAKE" ] || { echo "skipped: $MAKE not built"; exit 77; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
mkdir "$T/in" "$T/out"
# the small files only (the large ones are for bench-style measuring)
"$MAKE" --write "$T/in" >/dev/null || { echo "FAIL: cannot write the files"; exit 1; }
rm -f "$T"/in/*_8M.c3d "$T"/in/*_64M.c3d "$T"/in/*_60M.c3d

# every file, every command: exit 0 or a documented code, no temp files
for f in "$T"/in/*.c3d; do
  b=$(basename "$f" .c3d)
  timeout 20 "$OFM" c3d info "$f" >"$T/out/$b.txt" 2>"$T/out/$b.err"
  rc=$?; check "[ $rc -eq 0 ]"; [ $rc -eq 0 ] || echo "  c3d info $b.c3d: $(head -c 300 "$T/out/$b.err")"
  timeout 20 "$OFM" c3d export "$f" -o "$T/out/$b.csv" 2>>"$T/out/$b.err"
  rc=$?; check "[ $rc -eq 0 ]"; [ $rc -eq 0 ] || echo "  c3d export $b.c3d: $(head -c 300 "$T/out/$b.err")"
  timeout 20 "$OFM" c3d copy "$f" "$T/out/$b.c3d" 2>>"$T/out/$b.err"
  rc=$?; check "[ $rc -eq 0 ]"; [ $rc -eq 0 ] || echo "  c3d copy $b.c3d: $(head -c 300 "$T/out/$b.err")"
  # no control characters but newlines in what the terminal sees
  check "! LC_ALL=C grep -q \$'[\\x01-\\x09\\x0b-\\x1f\\x7f]' '$T/out/$b.txt' '$T/out/$b.err'"
done
check "[ -z \"\$(ls -A '$T/out' | grep -v -E '\\.(txt|err|csv|c3d)\$')\" ]"

# ACTUAL_END_FIELD = 2^32-1 with 0 points, 0 analog: 0 frames, a warning
check "[ \"\$(cat '$T/out/endless.csv')\" = frame ]"
check "grep -q 'hold no data' '$T/out/endless.err'"
check "[ \$(stat -c %s '$T/out/endless.c3d') -lt 4096 ]"
# NaN / inf coordinates: empty cells, no nan in the CSV
check "! grep -q -i 'nan\\|inf' '$T/out/nan.csv'"
check "grep -q '^2,,,,,,\$' '$T/out/nan.csv'"
# 65535 equal labels: 65535 distinct column names, A_65535 the last
check "[ \$(head -1 '$T/out/same65535.csv' | tr ',' '\\n' | grep -c '_X\$') -eq 65535 ]"
check "[ \$(head -1 '$T/out/same65535.csv' | tr ',' '\\n' | sort | uniq -d | wc -l) -eq 0 ]"
check "head -1 '$T/out/same65535.csv' | grep -q ',A_65535_Z\$'"
# MotionMonitor-like shape: parameters used, with a warning; rate kept
check "grep -q 'ANALOG:USED 2 x 7' '$T/out/motionmonitor.err'"
check "grep -q '7 samples per frame, 980 Hz' '$T/out/motionmonitor.txt'"
"$OFM" c3d info "$T/out/evart.c3d" >"$T/ev.txt"
check "grep -q '17 samples per frame, 1000 Hz' '$T/ev.txt'"

# non-regular inputs are refused at once, naming the file
mkfifo "$T/pipe.c3d"
for p in /dev/zero "$T/pipe.c3d" "$T/in"; do
  timeout 10 "$OFM" c3d info "$p" >/dev/null 2>"$T/err"; rc=$?
  check "[ $rc -eq 3 ]"
  check "grep -q 'not a regular file\\|is a folder' '$T/err'"
  check "[ \$(wc -l < '$T/err') -eq 1 ]"
done
timeout 10 "$OFM" static /dev/zero -o "$T/x.calib" >/dev/null 2>"$T/err"; rc=$?
check "[ $rc -eq 3 ]"
# the other two readers, calibration and settings, on the same inputs
"$OFM" demo "$T/demo" >/dev/null 2>&1 || { echo "FAIL: ofm demo"; fail=1; }
for p in /dev/zero "$T/pipe.c3d" "$T/in"; do
  timeout 10 "$OFM" dynamic "$T/demo/dynamic.c3d" --calib "$p" -o "$T/x.c3d" >/dev/null 2>"$T/err"; rc=$?
  check "[ $rc -eq 3 ] && grep -q 'not a regular file\\|is a folder' '$T/err'"
  timeout 10 "$OFM" static "$T/demo/static.c3d" --settings "$p" -o "$T/x.calib" >/dev/null 2>"$T/err"; rc=$?
  check "[ $rc -eq 3 ] && grep -q 'not a regular file\\|is a folder' '$T/err'"
done
check "[ ! -e '$T/x.c3d' ] && [ ! -e '$T/x.calib' ]"
timeout 10 "$OFM" c3d copy "$T/in/nan.c3d" "$T/x.c3d" >/dev/null 2>&1 </dev/null
check "[ -s '$T/x.c3d' ]"

# a file name carrying an OSC sequence reaches the terminal escaped from
# every command's error and warning lines (cli_fail, cli_eprintf)
bad="$T/in/osc$(printf '\033]0;owned\007')name.c3d"
printf x > "$bad"   # too short: every command fails, naming it
for c in "static" "dynamic --calib $bad" "events" "cycles" "report" "plot" "c3d export"; do
  timeout 20 $OFM $c "$bad" -o "$T/osc.out" >/dev/null 2>"$T/err"
  check "! LC_ALL=C grep -q \$'[\\x01-\\x09\\x0b-\\x1f\\x7f]' '$T/err'"
  check "grep -q 'osc.x1b' '$T/err'"
done

exit $fail
