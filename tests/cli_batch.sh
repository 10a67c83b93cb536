#!/bin/bash
# cli_batch.sh — `ofm batch` over a small tree of sessions.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
DEF=$SHARED/data/openofm/Default
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

"$OFM" batch >/dev/null 2>&1; check '[ $? -eq 2 ]'
"$OFM" batch --help > "$T/help.txt"; check '[ $? -eq 0 ]'
check 'grep -q "usage: ofm batch" "$T/help.txt"'
# every exit status is documented, warnings keep 0
for c in 0 1 2 3 4; do check "grep -q '^  $c  ' \"\$T/help.txt\""; done
check 'grep -q "^  0  .*warnings" "$T/help.txt"'
check 'grep -q "^  1  .*no session found" "$T/help.txt"'
"$OFM" batch "$T" -j 0 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" batch "$T" --version 2.0 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" batch /nonexistent/dir 2>/dev/null; check '[ $? -eq 3 ]'

[ -f "$DEF/dynamic.c3d" ] || { echo "shared data not found under $SHARED: skipped (set OFM_SHARED to the shared folder, or put it beside the checkout as ../shared)"; [ $fail -eq 0 ] && exit 77; exit 1; }

R=$T/root
mkdir -p "$R/s1/empty" "$R/s2" "$R/nostatic" "$R/deep/a/b"
cp "$DEF/static.c3d" "$R/s1/Subject_STATIC01.c3d"     # case-insensitive match
cp "$DEF/dynamic.c3d" "$R/s1/walk1.c3d"
cp "$DEF/dynamic.c3d" "$R/s1/walk2.C3D"
cp "$DEF/dynamic_processed.c3d" "$R/s1/walk1_processed.c3d"
cp "$DEF/static.c3d" "$R/s2/static.c3d"
cp "$DEF/dynamic.c3d" "$R/s2/w.c3d"
echo "not a c3d" > "$R/s2/bad.c3d"
cp "$DEF/dynamic.c3d" "$R/nostatic/x.c3d"
cp "$DEF/static.c3d" "$R/deep/a/b/cal_static.c3d"
cp "$DEF/dynamic.c3d" "$R/deep/a/b/t.c3d"
ln -s .. "$R/s1/loop"             # symlink to an ancestor
ln -s ../s2 "$R/deep/s2link"      # symlink to a sibling session
(cd "$R" && find . -type f | sort | xargs md5sum) > "$T/before.md5"

# dry run: the plan, nothing written
"$OFM" batch "$R" -n > "$T/plan.txt"; check '[ $? -eq 0 ]'
check 'grep -q "dry run: 3 session(s), 5 trial(s) to process, 2 not processed" "$T/plan.txt"'
check 'grep -q "^  static  .*s1/Subject_STATIC01.c3d$" "$T/plan.txt"'
check 'grep -q "^  walking .*s1/walk2.C3D -> .*s1/walk2.ofm.c3d$" "$T/plan.txt"'
check '[ -z "$(find "$R" -name "*.ofm.c3d")" ]'

"$OFM" batch "$R" -j 2 > "$T/out.txt" 2>"$T/err.txt"; check '[ $? -eq 1 ]'     # bad.c3d fails
check 'grep -q "3 session(s), processed 4, skipped 2, failed 1" "$T/out.txt"'
check 'grep -Eq "failed  .*s2(link)?/bad.c3d: " "$T/out.txt"'
check 'grep -q "skipped .*nostatic/x.c3d: no static trial" "$T/out.txt"'
check 'grep -q "skipped .*walk1_processed.c3d" "$T/out.txt"'
# not a terminal: one plain line per trial
check '[ $(grep -c "^\[[0-9]*/5\] " "$T/err.txt") -eq 5 ]'
for f in s1/walk1.ofm.c3d s1/walk2.ofm.c3d s2/w.ofm.c3d deep/a/b/t.ofm.c3d; do
  check "[ -s \"\$R/$f\" ]"
done
check '[ ! -e "$R/s2/bad.ofm.c3d" ] && [ ! -e "$R/nostatic/x.ofm.c3d" ]'
check '[ -z "$(find "$R" -name "*tmp*")" ]'
# inputs untouched
(cd "$R" && md5sum -c --quiet "$T/before.md5"); check '[ $? -eq 0 ]'

# same bytes as `ofm process` on the same pair (one pipeline, two front ends)
"$OFM" process --static "$R/s2/static.c3d" --dynamic "$R/s2/w.c3d" -o "$T/p.c3d"; check '[ $? -eq 0 ]'
cmp -s "$T/p.c3d" "$R/s2/w.ofm.c3d"; check '[ $? -eq 0 ]'

# the output carries OFM channels and the version tag; its angles are ours
"$OFM" c3d info "$R/s1/walk1.ofm.c3d" > "$T/info.txt"; check '[ $? -eq 0 ]'
check 'grep -q "RHFTBA" "$T/info.txt"'
check 'grep -q "OFMVersion" "$T/info.txt"'
"$OFM" plot "$R/s1/walk1.ofm.c3d" -o "$T/w.svg"; check '[ $? -eq 0 ]'
# same file processed by the validate path agrees with Vicon
mkdir -p "$T/val/S"
cp "$DEF/static.c3d" "$T/val/S/static.c3d"; cp "$DEF/dynamic.c3d" "$T/val/S/dynamic.c3d"
cp "$R/s1/walk1.ofm.c3d" "$T/val/S/dynamic_processed.c3d"
"$OFM" validate "$T/val" --json > "$T/self.json"; check '[ $? -eq 0 ]'
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 - "$T/self.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
# batch output vs our own pipeline: identical up to float32 storage
for c in d["subjects"][0]["channels"]:
    for k in c["components"]:
        assert k["max_abs"] < 1e-3, (c["name"], k)
PY
fi

# second run: our outputs are skipped, results identical with -j 1
cp "$R/s1/walk1.ofm.c3d" "$T/first.c3d"
rm "$R/s2/bad.c3d"
"$OFM" batch "$R" -j 1 -q > "$T/out2.txt"; check '[ $? -eq 0 ]'
check 'grep -q "processed 4, skipped 6, failed 0" "$T/out2.txt"'
cmp -s "$T/first.c3d" "$R/s1/walk1.ofm.c3d"; check '[ $? -eq 0 ]'

# on a terminal, the progress bar's last line and the summary agree: done =
# processed + failed, and the same rate (util-linux script(1) gives a tty).
# Not under Wine: there the terminal is Wine's console, which repaints what
# ofm.exe writes with its own escapes (cursor hiding around every character)
notty=""
[ "${OFM_TARGET:-}" = windows ] && notty="the terminal is Wine's console, which rewrites the bytes with its own escapes"
if [ -n "$notty" ]; then
  echo "skipped on Windows: the progress bar's last line vs the summary ($notty)"
elif command -v script >/dev/null 2>&1; then
  rm -f "$R"/*/*.ofm.c3d "$R"/*/*/*/*.ofm.c3d
  script -qec "\"$OFM\" batch \"$R\" -j 2" /dev/null | tr '\r' '\n' >"$T/tty.txt"
  bar=$(grep -a '^\[#' "$T/tty.txt" | tail -1)
  sum=$(grep -a '^ofm batch: .* session(s)' "$T/tty.txt")
  bar_done=$(echo "$bar" | sed -n 's/^\[[#.]*\] \([0-9]*\)\/.*/\1/p')
  bar_failed=$(echo "$bar" | sed -n 's/.*, \([0-9]*\) failed.*/\1/p'); bar_failed=${bar_failed:-0}
  bar_rate=$(echo "$bar" | sed -n 's/.* \([0-9]*\) trials\/s.*/\1/p')
  sum_ok=$(echo "$sum" | sed -n 's/.*processed \([0-9]*\).*/\1/p')
  sum_failed=$(echo "$sum" | sed -n 's/.*failed \([0-9]*\)\( (\([0-9]*\) before processing)\)\{0,1\} in .*/\1/p')
  sum_early=$(echo "$sum" | sed -n 's/.*(\([0-9]*\) before processing).*/\1/p'); sum_early=${sum_early:-0}
  sum_rate=$(echo "$sum" | sed -n 's/.*(\([0-9]*\) trials\/s).*/\1/p')
  check '[ -n "$bar_done" ] && [ -n "$sum_ok" ] && [ -n "$bar_rate" ] && [ -n "$sum_rate" ]'
  check '[ "$bar_done" -eq $((sum_ok + sum_failed - sum_early)) ]'
  check '[ "$bar_failed" -eq $((sum_failed - sum_early)) ]'
  check '[ "$bar_rate" = "$sum_rate" ]'
  [ $fail -eq 0 ] || { echo "bar: $bar"; echo "summary: $sum"; }
  "$OFM" batch "$R" -j 1 -q >/dev/null 2>&1   # back to the state the next checks expect
fi

# --update skips trials whose output is newer than the trial and its static
"$OFM" batch "$R" -u -q > "$T/out5.txt"; check '[ $? -eq 0 ]'
check 'grep -q "processed 0, skipped 10 (4 up to date), failed 0" "$T/out5.txt"'
# with nothing processed the summary gives no rate (trials failing at once
# with their static made it tens of thousands a second)
check '! grep -q "trials/s" "$T/out5.txt"'
# -u -q counts the up-to-date trials, it does not list them (nor, quiet, any skip)
check '! grep -q "^  skipped" "$T/out5.txt"'
"$OFM" batch "$R" -u > "$T/out5v.txt" 2>/dev/null; check '[ $? -eq 0 ]'
check '! grep -q "output newer" "$T/out5v.txt"'
check 'grep -q "^  skipped .*no static trial" "$T/out5v.txt"'
touch -d "+5 seconds" "$R/s1/walk2.C3D"            # a newer trial
"$OFM" batch "$R" -u -q > "$T/out6.txt"; check '[ $? -eq 0 ]'
check 'grep -q "processed 1, skipped 9 (3 up to date), failed 0" "$T/out6.txt"'
touch -d "+10 seconds" "$R/deep/a/b/cal_static.c3d"   # a newer static: its session again
"$OFM" batch "$R" -u -n > "$T/plan2.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^  walking .*deep/a/b/t.c3d" "$T/plan2.txt"'
check '[ $(grep -c "^  walking " "$T/plan2.txt") -eq 2 ]'   # t.c3d, and walk2 (still in the future)

# --out mirrors the tree and leaves ROOT alone
rm -f "$R"/s1/*.ofm.c3d "$R"/s2/*.ofm.c3d "$R"/deep/a/b/*.ofm.c3d
"$OFM" batch "$R" --out "$T/o" -q > "$T/out3.txt"; check '[ $? -eq 0 ]'
check '[ -s "$T/o/s1/walk1.ofm.c3d" ] && [ -s "$T/o/deep/a/b/t.ofm.c3d" ]'
check '[ -z "$(find "$R" -name "*.ofm.c3d")" ]'
cmp -s "$T/first.c3d" "$T/o/s1/walk1.ofm.c3d"; check '[ $? -eq 0 ]'

# custom static pattern matching nothing: no session is an error, said plainly
"$OFM" batch "$R/s2" --static-pattern "*calib*" -q > "$T/out4.txt" 2> "$T/err4.txt"; check '[ $? -eq 1 ]'
check 'grep -q "^ofm batch: no session found under .*/s2: no file matches --static-pattern .\*calib\*." "$T/err4.txt"'
check '[ ! -s "$T/out4.txt" ]'
"$OFM" batch "$R/s2" --static-pattern "*calib*" -n > /dev/null 2>&1; check '[ $? -eq 1 ]'
mkdir "$T/none"
"$OFM" batch "$T/none" > /dev/null 2> "$T/err7.txt"; check '[ $? -eq 1 ]'
check 'grep -q "no session found under .*/none: no .c3d file" "$T/err7.txt"'

# settings: a bad settings file is a usage/format error before any work
echo "subject_params: [1, 2]" > "$T/bad.yml"
"$OFM" batch "$R" --settings "$T/bad.yml" -q >/dev/null 2>&1; check '[ $? -eq 4 ]'
"$OFM" batch "$R" --settings "$T/no-such.yml" -q >/dev/null 2>&1; check '[ $? -eq 3 ]'
"$OFM" batch "$R/s2" -q > /dev/null; check '[ $? -eq 0 ]'
cp "$R/s2/w.ofm.c3d" "$T/base.c3d"
"$OFM" batch "$R/s2" --set RHindFootFlat=1 -q > /dev/null; check '[ $? -eq 0 ]'
check '[ -s "$R/s2/w.ofm.c3d" ] && [ -s "$T/base.c3d" ]'
cmp -s "$R/s2/w.ofm.c3d" "$T/base.c3d"; check '[ $? -eq 1 ]'     # option changed the result

# ---- skipped feet and ambiguous statics -------------------------------------
# a copy with RHEE renamed (one occurrence: the POINT:LABELS entry) lacks the
# right foot: its static calibrates the left foot only, its walking trial
# processes the left foot only (the library says so in .warning)
noheel() { perl -0777 -pe 's/RHEE/RHEX/' "$1" > "$2"; }
W=$T/warn
mkdir -p "$W/amb" "$W/skipstatic" "$W/skipwalk"
cp "$DEF/static.c3d" "$W/amb/static1.c3d"
cp "$DEF/static.c3d" "$W/amb/Static2.c3d"
cp "$DEF/dynamic.c3d" "$W/amb/w.c3d"
noheel "$DEF/static.c3d" "$W/skipstatic/static.c3d"
cp "$DEF/dynamic.c3d" "$W/skipstatic/w1.c3d"
cp "$DEF/dynamic.c3d" "$W/skipstatic/w2.c3d"
cp "$DEF/static.c3d" "$W/skipwalk/static.c3d"
noheel "$DEF/dynamic.c3d" "$W/skipwalk/w.c3d"
cp "$DEF/dynamic.c3d" "$W/skipwalk/ok.c3d"
check '[ $(grep -c -a RHEE "$W/skipwalk/w.c3d") -eq 0 ] && [ $(grep -c -a RHEX "$W/skipwalk/w.c3d") -eq 1 ]'

"$OFM" batch "$W" -j 2 > "$T/wout.txt" 2> "$T/werr.txt"; check '[ $? -eq 1 ]'   # amb fails
check 'grep -q "3 session(s) (1 failed), processed 4 (3 with warnings), skipped 0, failed 1 " "$T/wout.txt"'
# the ambiguous session names both candidates and the way out
check 'grep -q "failed  session .*/amb: 2 files match --static-pattern .\*static\*.: Static2.c3d, static1.c3d;.*--static-pattern" "$T/wout.txt"'
check 'grep -q "failed  .*/amb/w.c3d: not processed: several static trials" "$T/wout.txt"'
check '[ ! -e "$W/amb/w.ofm.c3d" ]'
# other sessions went on, warnings on the per-trial lines
for f in skipstatic/w1 skipstatic/w2 skipwalk/w skipwalk/ok; do check "[ -s \"\$W/$f.ofm.c3d\" ]"; done
check 'grep -q "^\[[0-9]/4\] .*skipwalk/w.c3d: ok (warning: walking trial: right foot skipped, it lacks RHEE)$" "$T/werr.txt"'
check 'grep -q "^\[[0-9]/4\] .*skipwalk/ok.c3d: ok$" "$T/werr.txt"'
check 'grep -q "^\[[0-9]/4\] .*skipstatic/w1.c3d: ok (warning: walking trial: right foot skipped, it lacks a static calibration)$" "$T/werr.txt"'
# the static's warning once for its session, not once per trial
check '[ $(grep -c "static trial: right foot skipped, it lacks RHEE" "$T/werr.txt") -eq 1 ]'
check 'grep -q "^ofm batch: warning: .*skipstatic/static.c3d: static trial: right foot skipped, it lacks RHEE$" "$T/werr.txt"'
check '[ $(grep -c "static trial: right foot skipped" "$T/wout.txt") -eq 1 ]'
check 'grep -q "^  warning .*skipwalk/w.c3d: walking trial: right foot skipped, it lacks RHEE$" "$T/wout.txt"'
check '[ $(grep -c "^  warning " "$T/wout.txt") -eq 2 ]'   # skipstatic once + skipwalk/w

# warnings alone keep exit 0
"$OFM" batch "$W/skipwalk" -q > "$T/wout2.txt" 2> "$T/werr2.txt"; check '[ $? -eq 0 ]'   # skipped 2: the first run's outputs
check 'grep -q "1 session(s), processed 2 (1 with warnings), skipped 2, failed 0 " "$T/wout2.txt"'
check '[ ! -s "$T/werr2.txt" ]'                   # -q: no progress, no stderr warning
"$OFM" batch "$W/skipstatic" -q > "$T/wout3.txt"; check '[ $? -eq 0 ]'
check 'grep -q "processed 2 (2 with warnings), skipped 2, failed 0 " "$T/wout3.txt"'
check '[ $(grep -c "^  warning " "$T/wout3.txt") -eq 1 ]'
# no warning: the summary is unchanged
"$OFM" batch "$R/s2" -q > "$T/wout4.txt"; check '[ $? -eq 0 ]'
check 'grep -q "1 session(s), processed 1, skipped 1, failed 0 " "$T/wout4.txt"'

# dry run shows the failed session and exits 1; a narrower pattern resolves it
"$OFM" batch "$W/amb" -n > "$T/wplan.txt"; check '[ $? -eq 1 ]'
check 'grep -q "^  FAILED  2 files match --static-pattern" "$T/wplan.txt"'
check 'grep -q "dry run: 1 session(s) (1 failed), 0 trial(s) to process" "$T/wplan.txt"'
"$OFM" batch "$W/amb" --static-pattern 'static1*' -n > "$T/wplan2.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^  static  .*amb/static1.c3d$" "$T/wplan2.txt"'

# on a terminal the warning is a line of its own above the bar (script(1)
# gives ofm a pseudo-terminal; bsdutils is essential on Debian)
if [ -n "$notty" ]; then
  echo "skipped on Windows: the warning above the bar on a terminal ($notty)"
elif command -v script > /dev/null 2>&1; then
  rm -f "$W"/skipwalk/*.ofm.c3d
  script -qc "'$OFM' batch '$W/skipwalk' -j 1" /dev/null > "$T/wtty.txt" 2>&1
  check 'grep -q "warning .*skipwalk/w.c3d: walking trial: right foot skipped, it lacks RHEE" "$T/wtty.txt"'
  check 'grep -q "processed 2 (1 with warnings)" "$T/wtty.txt"'
fi


# ---- two trials, one output name -------------------------------------------
# trial.c3d and trial.C3D (and Trial.c3d: one name on a case-folding file
# system) all map to trial.ofm.c3d: one is processed, the others fail with
# the reason; both "ok" with one result lost was the bug
C=$T/case
mkdir -p "$C/s"
cp "$DEF/static.c3d" "$C/s/static.c3d"
cp "$DEF/dynamic.c3d" "$C/s/trial.c3d"
cp "$DEF/dynamic.c3d" "$C/s/trial.C3D"
cp "$DEF/dynamic.c3d" "$C/s/Trial.c3d"
cp "$DEF/dynamic.c3d" "$C/s/walk.c3d"
"$OFM" batch "$C" -j 2 > "$T/cout.txt" 2>&1; check '[ $? -eq 1 ]'
check 'grep -q "processed 2, skipped 0, failed 2 " "$T/cout.txt"'
check 'grep -q "failed  .*/s/trial.C3D: not processed: its output .*/s/trial.ofm.c3d is also the output of .*/s/Trial.c3d (the names differ only in case)" "$T/cout.txt"'
check 'grep -q "failed  .*/s/trial.c3d: not processed: its output .*/s/trial.ofm.c3d is also the output of .*/s/Trial.c3d" "$T/cout.txt"'
check 'grep -q "/s/Trial.c3d: ok" "$T/cout.txt"'
check '[ -s "$C/s/Trial.ofm.c3d" ] && [ -s "$C/s/walk.ofm.c3d" ] && [ ! -e "$C/s/trial.ofm.c3d" ]'
# the same with --out mirroring the tree
"$OFM" batch "$C" --out "$T/cmirror" -q > "$T/cout2.txt" 2>&1; check '[ $? -eq 1 ]'
check 'grep -q "processed 2, skipped 2, failed 2 " "$T/cout2.txt"'   # the first run's outputs skipped

# ---- --pig only: folders without a static -----------------------------------
# a folder of walking trials alone is a session: each trial runs Plug-in
# Gait from the values stored in it, byte for byte what `ofm dynamic TRIAL
# --pig only` writes; a folder with a static still uses it; a trial without
# the values fails naming the one missing (before, every such folder was
# "no static trial in this folder" and the run "no session found")
P=$T/pigonly
mkdir -p "$P/nost" "$P/withst" "$P/novalues"
cp "$DEF/dynamic.c3d" "$P/nost/w1.c3d"
cp "$DEF/dynamic_processed.c3d" "$P/nost/w2_processed.c3d"   # still never an input
cp "$DEF/static.c3d" "$P/withst/static.c3d"
cp "$DEF/dynamic.c3d" "$P/withst/w.c3d"
SOF=$SHARED/data/events/SofameHack-CP_CP_GMFCS1_01916_20130128_18.c3d  # no PiG values
if [ -f "$SOF" ]; then cp "$SOF" "$P/novalues/t.c3d"; else cp "$DEF/static.c3d" "$P/novalues/static.c3d"; fi
"$OFM" batch "$P" --pig only -n > "$T/pplan.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^  static  none (--pig only: each trial.s own stored values)$" "$T/pplan.txt"'
check 'grep -q "^  walking .*nost/w1.c3d -> .*nost/w1.ofm.c3d$" "$T/pplan.txt"'
check 'grep -q "^  static  .*withst/static.c3d$" "$T/pplan.txt"'
"$OFM" batch "$P" -n > "$T/pplan0.txt"   # without --pig only: no session there
check '! grep -q "static  none" "$T/pplan0.txt" && grep -q "^skip .*nost/w1.c3d: no static trial" "$T/pplan0.txt"'
"$OFM" batch "$P" --pig only -j 2 > "$T/pout.txt" 2>&1; prc=$?
if [ -f "$SOF" ]; then
  check '[ $prc -eq 1 ]'
  check 'grep -q "3 session(s), processed 2, skipped 1, failed 1" "$T/pout.txt"'
  check 'grep -q "failed  .*novalues/t.c3d: .*LLegLength is missing" "$T/pout.txt"'
  check '[ ! -e "$P/novalues/t.ofm.c3d" ]'
else
  check '[ $prc -eq 0 ]'
fi
"$OFM" dynamic "$P/nost/w1.c3d" --pig only -o "$T/pig_ref.c3d" 2>/dev/null; check '[ $? -eq 0 ]'
check 'cmp -s "$P/nost/w1.ofm.c3d" "$T/pig_ref.c3d"'
check '[ ! -e "$P/nost/w2_processed.ofm.c3d" ]'
# no session because no walking trial (outputs only): said so, not "no static"
mkdir -p "$T/onlyout"
cp "$P/nost/w1.ofm.c3d" "$T/onlyout/x.ofm.c3d"
"$OFM" batch "$T/onlyout" --pig only > /dev/null 2> "$T/pnone.txt"; check '[ $? -eq 1 ]'
check 'grep -q "no session found under .*: no walking trial (1 .c3d file(s) seen" "$T/pnone.txt"'
# -u: an output newer than its trial is up to date where there is no static
"$OFM" batch "$P" --pig only -u > "$T/pout2.txt" 2>&1
check 'grep -q "(2 up to date)" "$T/pout2.txt"'

exit $fail
