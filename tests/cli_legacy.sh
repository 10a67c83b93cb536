#!/bin/bash
# cli_legacy.sh — Vicon's older OFM plug-in on the command line: --plugin
# and --vicon-reruns (values, refusals), ofm dynamic on an archive trial
# with its own calibration (the rules said on stderr, written to the
# output's PROCESSING), ofm validate on a folder of processed trials
# without static trials, ofm compare's note on Vicon's re-runs. The trials
# are two of ../shared/data/events/biomechZoo_*.c3d (HC036A10: one run of
# Vicon's pipeline; HC039A17: three); without ../shared only the usage
# checks run.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
EV=$SHARED/data/events
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
RUN_DIR=$T

# ---- usage: no data needed -------------------------------------------------
run 2 "$OFM" dynamic x.c3d --calib x.c3d -o "$T/o.c3d" --plugin 2019
has "$T/err" "Plugin: '2019' is not 2020, legacy or auto"
run 2 "$OFM" dynamic x.c3d --calib x.c3d -o "$T/o.c3d" --vicon-reruns 9
has "$T/err" "ViconReruns: '9' is not auto or a count 1..8"
run 0 "$OFM" validate --help
has "$T/out" "--max-diff"
has "$T/out" "processed walking trials"
run 0 "$OFM" dynamic --help
has "$T/out" "--vicon-reruns K|auto"

if [ ! -f "$EV/biomechZoo_HC039A17.c3d" ]; then
    echo "cli_legacy: $checks usage checks, $failed failed; skipped the rest:" \
         "../shared/data/events/biomechZoo_*.c3d absent"
    [ "$failed" -eq 0 ] || exit 1
    exit 77
fi
EV=$(cd "$EV" && pwd) # the links below need an absolute path
ONE=$EV/biomechZoo_HC036A10.c3d
THREE=$EV/biomechZoo_HC039A17.c3d

# ---- ofm dynamic with the trial's own calibration --------------------------
run 0 "$OFM" dynamic "$THREE" --calib "$THREE" -o "$T/three.c3d" --events none \
    --vicon-reruns auto
has "$T/err" "Vicon's older OFM plug-in's rules (the calibration's HindFootDefn"
has "$T/err" "left heel as after 3 runs of Vicon's pipeline (its HE1 shows 3)"
# the output says which rules: read back as a calibration, the plug-in
# comes from its PROCESSING:OFMPlugin
run 0 "$OFM" dynamic "$THREE" --calib "$T/three.c3d" -o "$T/again.c3d" --events none
has "$T/err" "Vicon's older OFM plug-in's rules (asked for (Plugin))"
# the 2020 plug-in never smoothed the heel twice
run 2 "$OFM" dynamic "$THREE" --calib "$THREE" -o "$T/x.c3d" --plugin 2020 \
    --vicon-reruns 2
has "$T/err" "ViconReruns 2: only Vicon's older OFM plug-in"
absent "$T/x.c3d"
# the 2020 rules on the older plug-in's calibration: processed, nothing said
run 0 "$OFM" dynamic "$THREE" --calib "$THREE" -o "$T/new.c3d" --events none \
    --plugin 2020
if grep -q "older OFM plug-in" "$T/err"; then bad "2020 rules: said legacy"; else ok; fi

# ---- ofm compare: the reference's heel is that of 3 runs ---------------------
"$OFM" dynamic "$THREE" --calib "$THREE" -o "$T/one.c3d" --events none 2>/dev/null
run 0 "$OFM" compare "$T/one.c3d" "$THREE" --channels HFTBA
has "$T/out" "note: B: the left HE1 is the heel of 3 runs of Vicon's older pipeline"
has "$T/out" "are Vicon's"
# our output's HE1 is the heel it rebuilt (one run): nothing to say about A
if grep -q "note: A:" "$T/out"; then bad "compare: a note on our own output"; else ok; fi

# ---- ofm validate on a folder of processed trials ----------------------------
mkdir "$T/archive"
ln -s "$ONE" "$T/archive/one.c3d"
ln -s "$THREE" "$T/archive/three.c3d"
ln -s "$EV/BTKData_FunctionalWalk.c3d" "$T/archive/btk.c3d" # PiG's outputs only
# --pig off: the OFM's channels alone, the PiG-only walk ignored
run 0 "$OFM" validate "$T/archive" --vicon-reruns auto --max-diff 1e-3 --pig off
has "$T/out" "trial three.c3d (192 frames): Vicon plug-in legacy"
has "$T/out" "runs of Vicon's pipeline its HE1 shows: left 3, right 3; rebuilt: left 3, right 3"
has "$T/out" "kL   kR"
has "$T/out" "2 trial(s) checked, 1 file(s) ignored (no OFM or PiG outputs); threshold met"
has "$T/err" "btk.c3d: no OFM or Plug-in Gait output channel, not a processed walking trial: ignored"
# with Plug-in Gait (auto): its angles too, from the trials' stored values
run 0 "$OFM" validate "$T/archive" --vicon-reruns auto --max-diff 1e-3
has "$T/out" "trial btk.c3d (438 frames): Plug-in Gait's outputs only"
has "$T/out" "3 trial(s) checked; threshold met"
# one run, the model as it should be: Vicon's hindfoot is off, and said why
run 1 "$OFM" validate "$T/archive" --max-diff 1e-3
has "$T/out" "the differences in HFTFL, HFTBA, FFHFA it causes are Vicon's"
has "$T/out" "threshold EXCEEDED"
# JSON: the run counts per foot
run 0 "$OFM" validate "$T/archive/three.c3d" --vicon-reruns auto --json
check "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); t=d[\"trials\"][0]; assert d[\"mode\"] == \"archive\" and d[\"pass\"] and t[\"plugin\"] == \"legacy\" and t[\"vicon_runs\"][\"left\"][\"k\"] == 3 and t[\"vicon_runs\"][\"right\"][\"rebuilt\"] == 3' \"\$T/out\""
# a folder of C3D files none of which is a processed trial (for the OFM)
mkdir "$T/none"
ln -s "$EV/BTKData_FunctionalWalk.c3d" "$T/none/btk.c3d"
run 5 "$OFM" validate "$T/none" --pig off
has "$T/err" "no processed walking trial"
run 2 "$OFM" validate "$T/archive" --plot "$T/plots"
absent "$T/plots"

echo "cli_legacy: $checks checks, $failed failed"
[ "$failed" -eq 0 ] && [ "$fail" -eq 0 ]
