#!/bin/bash
# cli_demo.sh — `ofm demo` and `ofm compare` from the shell, with no shared
# data at all (the demo is the README's first command on a fresh clone):
# default folder via a temporary one, explicit folder, all four directions,
# the recovered angles in the summary, reruns, usage errors, and compare on
# the demo's outputs (text and JSON, identical files give 0).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-demo.XXXXXX")
trap 'rm -rf "$T"' EXIT
RUN_DIR=$T # run() leaves out and err there
files="static.c3d dynamic.c3d imposed.csv dynamic-v1.1.c3d dynamic-v1.1.csv dynamic-v1.0.c3d dynamic-v1.0.csv cycles-v1.1.csv report-v1.1.html cycles-v1.0.csv report-v1.0.html"

# the v1.1 recovery table: every number of the TIBA..HXFFA rows <= LIMIT
recovered_below() { # FILE LIMIT
    awk -v lim="$2" '
        /^v1.1: max/ { on = 1; next }
        on && /^  (TIBA|HFTBA|FFTBA|FFHFA|HXFFA|ArchHeightIndex) / {
            for (i = 2; i <= NF; i++) if ($i + 0 > lim) { print "too large: " $0; bad = 1 }
            rows++
        }
        on && /^$/ { on = 0 }
        END { if (rows != 6) { print "rows: " rows; bad = 1 }; exit bad }' "$1"
}

# the Plug-in Gait table: every row (pelvis, hip, knee, ankle, foot
# progression) within 5e-4 deg (float storage: 2.8e-4 reached; 0.087 deg
# before PiG's Davis constants placed the synthetic hips)
pig_below() { # FILE
    awk '
        /^Plug-in Gait: max/ { on = 1; next }
        on && /^  (PelvisAngles|HipAngles|KneeAngles|AnkleAngles|FootProgressAngles) / {
            for (i = 2; i <= NF; i++) if ($i + 0 > 0.0005 || $i == "nan" || $i == "inf") bad = 1; rows++ }
        on && /^$/ { on = 0 }
        END { if (rows != 5) { print "PiG rows: " rows; bad = 1 }; exit bad }' "$1"
}

# the kinetics table (the walk's two force plates): moments within 5 N mm/kg
# (2.6 reached, of up to 1870), powers within 0.06 W/kg (0.03 reached, of
# up to 2.4); what is left is PiG's differentiation (docs/synthetic.md)
kin_below() { # FILE
    awk '
        /^Plug-in Gait kinetics: max/ { on = 1; next }
        on && /^  (Ankle|Knee|Hip)Moment / { for (i = 2; i <= 7; i++) if ($i + 0 > 5 || $i == "nan" || $i == "inf") bad = 1; rows++ }
        on && /^  (Ankle|Knee|Hip)Power / { for (i = 2; i <= 3; i++) if ($i + 0 > 0.06 || $i == "nan" || $i == "inf") bad = 1; rows++ }
        on && /^$/ { on = 0 }
        END { if (rows != 6) { print "kinetics rows: " rows; bad = 1 }; exit bad }' "$1"
}

# ---- help and usage errors ---------------------------------------------------
run 0 "$OFM" demo --help
has "$T/out" "usage: ofm demo"
for o in --direction --noise --seed --cycles --version; do has "$T/out" "$o" "demo --help"; done
run 2 "$OFM" demo --direction +Z "$T/x"
run 2 "$OFM" demo --noise -1 "$T/x"
run 2 "$OFM" demo --noise abc "$T/x"
run 2 "$OFM" demo --version 2.0 "$T/x"
run 2 "$OFM" demo --bogus
run 2 "$OFM" demo "$T/a" "$T/b"
if [ "$(wc -l <"$T/err")" -eq 1 ]; then ok; else bad "usage error is not one line"; fi

# ---- default folder: ./ofm-demo, through a temporary folder ---------------------
mkdir "$T/cwd"
(cd "$T/cwd" && "$OFM" demo >"$T/out" 2>"$T/err")
if [ $? -eq 0 ]; then ok; else bad "ofm demo in an empty folder"; cat "$T/err" >&2; fi
for f in $files; do
    if [ -s "$T/cwd/ofm-demo/$f" ]; then ok; else bad "ofm-demo/$f missing"; fi
done
if [ -z "$(ls -A "$T/cwd" | grep -v '^ofm-demo$')" ]; then ok; else bad "left behind: $(ls -A "$T/cwd")"; fi
has "$T/out" "walking along +X"
has "$T/cwd/ofm-demo/report-v1.1.html" "id=\"panel-HFTBA-sagittal\"" "the demo report"
has "$T/cwd/ofm-demo/cycles-v1.1.csv" "trial,side,cycle,channel,component,percent,value" "the demo cycles"
# as ofm process writes them: Plug-in Gait's angles and kinetics beside the
# foot, and the report's rows above it (its kinetics from whole cycles)
for p in panel-PelvisAngles-sagittal panel-KneeAngles-sagittal panel-FootProgressAngles-transverse panel-HipMoment-sagittal panel-AnklePower panel-NormalisedGRF-Z pig-discrete kinetic-discrete; do
    has "$T/cwd/ofm-demo/report-v1.1.html" "id=\"$p\"" "the demo report's Plug-in Gait rows"
done
if grep -q "no complete cycle" "$T/cwd/ofm-demo/report-v1.1.html"; then bad "a demo report panel has no complete cycle"; else ok; fi
has "$T/cwd/ofm-demo/dynamic-v1.1.csv" "LKneeAngles_X" "the demo CSV's PiG angles"
has "$T/cwd/ofm-demo/dynamic-v1.1.csv" "RAnkleMoment_X" "the demo CSV's kinetics"
if recovered_below "$T/out" 0.001; then ok; else bad "v1.1 recovery above 1e-3 deg through C3D"; cat "$T/out" >&2; fi
if pig_below "$T/out"; then ok; else bad "Plug-in Gait recovery"; cat "$T/out" >&2; fi
if kin_below "$T/out"; then ok; else bad "Plug-in Gait kinetics recovery"; cat "$T/out" >&2; fi
# a rerun replaces the demo's files and keeps anything else
echo keep >"$T/cwd/ofm-demo/notes.txt"
(cd "$T/cwd" && "$OFM" demo --direction -Y >"$T/out" 2>"$T/err")
if [ $? -eq 0 ]; then ok; else bad "rerun"; fi
has "$T/out" "walking along -Y"
has "$T/cwd/ofm-demo/notes.txt" "keep" "rerun kept notes.txt"

# ---- explicit folders, every direction -------------------------------------------
for d in +X -X +Y -Y; do
    run 0 "$OFM" demo "$T/d$d" --direction "$d" --version 1.1
    has "$T/out" "walking along $d"
    if recovered_below "$T/out" 0.001; then ok; else bad "direction $d recovery"; cat "$T/out" >&2; fi
    if [ -e "$T/d$d/dynamic-v1.0.c3d" ]; then bad "--version 1.1 wrote v1.0"; else ok; fi
done
# --pig off: the OFM alone in the outputs and the report (the tables still print)
run 0 "$OFM" demo "$T/nopig" --pig off --version 1.1
if grep -q "LKneeAngles" "$T/nopig/dynamic-v1.1.csv" || grep -q "panel-KneeAngles" "$T/nopig/report-v1.1.html"; then
    bad "--pig off wrote Plug-in Gait"; else ok; fi
has "$T/nopig/report-v1.1.html" "id=\"panel-HFTBA-sagittal\"" "the OFM-only demo report"
if pig_below "$T/out"; then ok; else bad "--pig off: Plug-in Gait table"; fi
run 2 "$OFM" demo "$T/x" --pig only
# a session of Plug-in Gait alone (--pig only): its report names no OFM
# version and has no foot rows; its band records no OFM version and goes
# with OFM v1.1 trials without a warning; one report takes both
P=$T/pigonly
mkdir "$P"
run 0 "$OFM" process --static "$T/cwd/ofm-demo/static.c3d" --dynamic "$T/cwd/ofm-demo/dynamic.c3d" --pig only --plates L=1,R=2 -o "$P/walk.c3d"
run 0 "$OFM" report "$P/walk.c3d" -o "$P/report.html"
has "$P/report.html" "<dt>Model</dt><dd>Plug-in Gait lower body" "the Plug-in Gait report's model"
has "$P/report.html" 'id="panel-KneeAngles-sagittal"' "the Plug-in Gait report"
if grep -q 'panel-TIBA\|Oxford Foot Model v\|not in these trials' "$P/report.html"; then bad "the Plug-in Gait report has OFM rows or version"; else ok; fi
run 0 "$OFM" norms build "$P/walk.c3d" -o "$P/band.csv"
if grep -qx "# model_version," "$P/band.csv"; then ok; else bad "the Plug-in Gait band records an OFM version: $(grep model_version "$P/band.csv")"; fi
has "$T/err" "Plug-in Gait alone (no OFM version)"
run 0 "$OFM" report "$T/cwd/ofm-demo/dynamic-v1.1.c3d" --norms "$P/band.csv" -o "$P/v11.html"
if grep -q "warning" "$T/err"; then bad "a Plug-in Gait band under v1.1 trials warned: $(cat "$T/err")"; else ok; fi
run 0 "$OFM" report "$T/cwd/ofm-demo/dynamic-v1.1.c3d" "$P/walk.c3d" -o "$P/both.html"
has "$P/both.html" "Oxford Foot Model v1.1 and Plug-in Gait lower body" "a v1.1 and a Plug-in Gait trial in one report"
# noise: errors of a few degrees, not 0 and not absurd
run 0 "$OFM" demo "$T/noisy" --noise 0.5 --seed 3
if recovered_below "$T/out" 0.001 >/dev/null; then bad "noise had no effect"; else ok; fi
if recovered_below "$T/out" 15; then ok; else bad "noise 0.5 mm gave > 15 deg"; cat "$T/out" >&2; fi

# ---- compare on the demo outputs -----------------------------------------------
D=$T/d+X
run 0 "$OFM" compare "$D/dynamic-v1.1.c3d" "$D/dynamic-v1.1.c3d"
has "$T/out" "mean RMSE 0   mean NRMSE 0"   # identical files: exactly zero
run 0 "$OFM" compare "$T/cwd/ofm-demo/dynamic-v1.1.c3d" "$T/cwd/ofm-demo/dynamic-v1.0.c3d" --channels HXFFA --json
has "$T/out" '"name": "RHXFFA", "component": "Z"'
has "$T/out" '"worst_rmse": {"name":'
if [ -x /usr/bin/python3 ]; then # the JSON check needs Debian's python3, on PATH or not
    if /usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$T/out" 2>/dev/null; then ok
    else bad "compare --json is not valid JSON"; cat "$T/out" >&2; fi
fi
run 5 "$OFM" compare "$D/dynamic-v1.1.c3d" "$D/dynamic-v1.1.c3d" --channels NOPE
run 5 "$OFM" compare "$D/static.c3d" "$D/dynamic.c3d"
run 2 "$OFM" compare "$D/dynamic-v1.1.c3d"
run 3 "$OFM" compare "$D/absent.c3d" "$D/dynamic.c3d"
run 0 "$OFM" compare --help
has "$T/out" "usage: ofm compare"

# the demo's walking trial and outputs carry the imposed gait events, and
# detection from its markers finds each within one frame (10 ms)
run 0 "$OFM" events "$D/dynamic-v1.1.c3d" --json
if [ -x /usr/bin/python3 ]; then
  cp "$T/out" "$T/imposed.json"
  /usr/bin/python3 -c 'import json,sys; e=json.load(open(sys.argv[1])); assert len(e)>=8 and {x["label"] for x in e}=={"Foot Strike","Foot Off"}' "$T/imposed.json" && ok || bad "demo events missing"
  run 0 "$OFM" events "$D/dynamic.c3d" --replace --json --method zeni
  /usr/bin/python3 - "$T/imposed.json" "$T/out" <<'PY' && ok || bad "detected demo events not within 1 frame of the imposed ones"
import json, sys
imp = json.load(open(sys.argv[1])); det = json.load(open(sys.argv[2]))
assert len(det) >= len(imp) - 2, (len(det), len(imp))
for d in det:
    best = min(abs(d["time"] - i["time"]) for i in imp if i["context"] == d["context"] and i["label"] == d["label"])
    print(d["context"], d["label"], "%.4f" % d["time"], "error %.1f ms" % (1000 * best))
    assert best <= 0.0101, best
PY
fi


# ---- a lab's folder is never overwritten without --force --------------------
mkdir -p "$T/lab"
echo "the lab's own static" >"$T/lab/static.c3d"
echo "the lab's own walk" >"$T/lab/dynamic.c3d"
run 2 "$OFM" demo "$T/lab"
has "$T/err" "refusing to write into $T/lab: it holds" "demo into a lab"
has "$T/err" "--force"
grep -qx "the lab's own static" "$T/lab/static.c3d" && ok || bad "the lab's static.c3d was replaced"
grep -qx "the lab's own walk" "$T/lab/dynamic.c3d" && ok || bad "the lab's dynamic.c3d was replaced"
[ ! -e "$T/lab/imposed.csv" ] && ok || bad "demo wrote into the refused folder"
mkdir -p "$T/notes" && echo x >"$T/notes/notes.txt"
run 2 "$OFM" demo "$T/notes"
has "$T/err" "it holds notes.txt"
# an earlier demo's folder (its stamp) is rerun in place, other files kept;
# without the stamp the same files are a lab's
run 0 "$OFM" demo "$T/again"
[ -e "$T/again/.ofm-demo" ] && ok || bad "no demo stamp"
echo mine >"$T/again/mine.txt"
run 0 "$OFM" demo "$T/again" --seed 2
grep -qx mine "$T/again/mine.txt" && ok || bad "rerun lost mine.txt"
rm "$T/again/.ofm-demo"
run 2 "$OFM" demo "$T/again"
has "$T/err" "and was not made by ofm demo"
# --force writes there (the user asked for it)
run 0 "$OFM" demo "$T/lab" --force
[ -s "$T/lab/imposed.csv" ] && ! grep -q "lab's own" "$T/lab/static.c3d" && ok || bad "--force did not write"
# the default ./ofm-demo follows the same rule
mkdir -p "$T/cwd2/ofm-demo" && echo keep >"$T/cwd2/ofm-demo/static.c3d"
(cd "$T/cwd2" && "$OFM" demo >/dev/null 2>"$T/err"); rc=$?
[ "$rc" -eq 2 ] && grep -qx keep "$T/cwd2/ofm-demo/static.c3d" && ok || bad "default folder: exit $rc"

echo "$checks checks, $failed failed"
[ "$failed" -eq 0 ]
