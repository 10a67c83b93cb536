#!/bin/bash
# cli_validate_pig_archive.sh — `ofm validate` on Vicon-processed walking
# trials without static trials covers Plug-in Gait's angles, run from the
# values each trial's PROCESSING stores (as `ofm dynamic T --pig only`):
# the 14 walks of ../shared/data/events/ that carry PiG outputs, and
# Default's processed trial, whose stored marker diameter (8 mm, the OFM's)
# is not the one its PiG ran with (14 mm: its rows are shown, not judged).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
EV=$SHARED/data/events
DEF=$SHARED/data/openofm/Default
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

if [ ! -f "$EV/BTKData_FunctionalWalk.c3d" ] || [ ! -f "$DEF/dynamic_processed.c3d" ]; then
    echo "skipped: the Vicon-processed walks of ../shared/data/events/ and the Default" \
         "subject (../shared or \$OFM_SHARED)"
    exit 77
fi

mkdir "$T/arch"
for f in "$EV"/biomechZoo_HC*.c3d "$EV/gaitalytics_test_small.c3d" "$EV/BTKData_FunctionalWalk.c3d"; do
    ln -s "$f" "$T/arch/"
done
"$OFM" validate "$T/arch" --json > "$T/a.json" 2>"$T/a.err"; check '[ $? -eq 0 ]'
# every PiG angle of every walk, judged and at the level test_pig_vicon
# holds: reached 2.0e-5 deg (gaitalytics) on the angles, 8.9e-5 deg on
# AbsAnkleAngle (HC040A14); asserted 5e-5 and 2e-4
check "/usr/bin/python3 - \"\$T/a.json\" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d['mode'] == 'archive' and d['pass'], d['pass']
assert len(d['trials']) == 14, [t['name'] for t in d['trials']]
worst = absa = 0
for t in d['trials']:
    assert 'error' not in t, t
    assert t['pig_channels'] == 12 and t['pig_check'] == 'agrees', (t['name'], t.get('pig_note'))
    pig = [c for c in t['channels'] if c['model'] == 'PiG']
    assert len(pig) == 12 and all(c['computed'] and c['judged'] for c in pig), t['name']
    assert all(k['frames'] > 150 for c in pig for k in c['components']), t['name']
    worst = max([worst] + [k['max_abs'] for c in pig if 'AbsAnkle' not in c['name'] for k in c['components']])
    absa = max([absa] + [k['max_abs'] for c in pig if 'AbsAnkle' in c['name'] for k in c['components']])
    assert abs(t['pig_max_abs'] - max(k['max_abs'] for c in pig for k in c['components'])) < 1e-12
ofm = [t for t in d['trials'] if any(c['model'] == 'OFM' for c in t['channels'])]
assert len(ofm) == 12 and all(t['plugin'] == 'legacy' for t in ofm)
pigonly = [t['name'] for t in d['trials'] if t['plugin'] is None]
assert sorted(pigonly) == ['BTKData_FunctionalWalk.c3d', 'gaitalytics_test_small.c3d'], pigonly
assert worst < 5e-5, worst
assert absa < 2e-4, absa
print('PiG worst %.2e deg, AbsAnkleAngle %.2e deg' % (worst, absa))
PY"
# the text report: PiG rows under the OFM's, a PiG column in the summary
"$OFM" validate "$T/arch" > "$T/a.txt" 2>/dev/null; check '[ $? -eq 0 ]'
check 'grep -q "^trial BTKData_FunctionalWalk.c3d (438 frames): Plug-in Gait.s outputs only$" "$T/a.txt"'
check 'grep -q "^  RKneeAngles " "$T/a.txt"'
check 'grep -q "marker diameter 14 mm from SEG:MARKER_DIAMETER; it matches the reference" "$T/a.txt"'
check 'grep -q "^14 trial(s) checked$" "$T/a.txt"'
# --pig off: the OFM's channels alone; the PiG-only walks are ignored
"$OFM" validate "$T/arch" --pig off --json > "$T/off.json" 2>"$T/off.err"; check '[ $? -eq 0 ]'
check "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert len(d[\"trials\"]) == 12 and all(t[\"pig_channels\"] == 0 for t in d[\"trials\"])' \"\$T/off.json\""
check 'grep -q "BTKData_FunctionalWalk.c3d: no OFM or Plug-in Gait output channel" "$T/off.err"'

# Default: the stored 8 mm is not Vicon's PiG diameter (its bones say 14):
# knee, hip, ankle rows not judged, the pelvis judged; thresholds hold the
# OFM's rows and the pelvis only
"$OFM" validate "$DEF/dynamic_processed.c3d" --max-diff 1e-3 > "$T/d.txt" 2>/dev/null; check '[ $? -eq 0 ]'
check 'grep -q "^  RKneeAngles .*(not judged)$" "$T/d.txt"'
check '! grep -q "^  RPelvisAngles .*(not judged)" "$T/d.txt"'
check 'grep -q "imply 14.0 mm.*rerun with --pig-marker-diameter 14$" "$T/d.txt"'
# with 14 mm every row is judged and agrees
"$OFM" validate "$DEF/dynamic_processed.c3d" --pig-marker-diameter 14 --max-diff 1e-3 --json \
  > "$T/d14.json" 2>/dev/null; check '[ $? -eq 0 ]'
check "/usr/bin/python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))[\"trials\"][0]; assert t[\"pig_check\"] == \"agrees\" and t[\"pig_max_abs\"] < 1e-4 and all(c[\"judged\"] for c in t[\"channels\"] if c[\"model\"] == \"PiG\"), t[\"pig_max_abs\"]' \"\$T/d14.json\""
# a diameter the user gives is judged: 8 mm given exceeds the threshold
"$OFM" validate "$DEF/dynamic_processed.c3d" --pig-marker-diameter 8 --max-diff 1e-3 > "$T/d8.txt" 2>/dev/null
check '[ $? -eq 1 ]'
check 'grep -q "threshold EXCEEDED" "$T/d8.txt"'

# a trial whose foot bones imply other static offsets than PiG ran with
# (gaitalytics' treadmill walk: none in its PROCESSING): --json names that
# verdict "static offsets" (it read past a table of three before) and the
# foot's rows (ankle, foot progression, AbsAnkleAngle) are not judged
if [ -f "$EV/gaitalytics_treadmill_events.c3d" ]; then
    "$OFM" validate "$EV/gaitalytics_treadmill_events.c3d" --json > "$T/o.json" 2>/dev/null
    check '[ $? -eq 0 ]'
    check "/usr/bin/python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))[\"trials\"][0]; u=sorted(c[\"name\"] for c in t[\"channels\"] if c[\"model\"] == \"PiG\" and not c[\"judged\"]); assert t[\"pig_check\"] == \"static offsets\" and u == sorted(s + n for s in \"LR\" for n in (\"AnkleAngles\", \"FootProgressAngles\", \"AbsAnkleAngle\")), (t[\"pig_check\"], u)' \"\$T/o.json\""
fi
exit $fail
