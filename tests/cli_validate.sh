#!/bin/bash
# cli_validate.sh — `ofm validate` on a Data_Validate-style folder made of a
# symlink to the shared Default subject.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
DEF=$SHARED/data/openofm/Default
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

# usage and i/o errors work without data
"$OFM" validate >/dev/null 2>&1; check '[ $? -eq 2 ]'
"$OFM" validate --help | grep -q 'usage: ofm validate'; check '[ $? -eq 0 ]'
"$OFM" validate --help | grep -q -- '--max-nrmse'; check '[ $? -eq 0 ]'
"$OFM" validate "$T" --bogus 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" validate "$T" --max-nrmse abc 2>/dev/null; check '[ $? -eq 2 ]'
"$OFM" validate "$T" --pig only 2>"$T/err"; check '[ $? -eq 2 ]'
check 'grep -q -- "--pig only: validate compares the OFM" "$T/err"'
"$OFM" validate /nonexistent/dir 2>/dev/null; check '[ $? -eq 3 ]'
mkdir "$T/empty"
"$OFM" validate "$T/empty" 2>"$T/err"; check '[ $? -eq 3 ]'
check 'grep -q "no subject folder" "$T/err"'

# ---- nothing compared is never a pass (trials from ofm demo, no shared data) ----
"$OFM" demo "$T/demo" --model 1.0 --cycles 1 >/dev/null; check '[ $? -eq 0 ]'
# a reference without any OFM channel (the raw walking trial)
mkdir -p "$T/nochan/S"
cp "$T/demo/static.c3d" "$T/demo/dynamic.c3d" "$T/nochan/S/"
cp "$T/demo/dynamic.c3d" "$T/nochan/S/dynamic_processed.c3d"
"$OFM" validate "$T/nochan" --max-nrmse 0.01 >"$T/o5" 2>"$T/e5"; check '[ $? -eq 5 ]'
check 'grep -q "nochan/S/dynamic_processed.c3d: no OFM channel in common" "$T/e5"'
check '! grep -q "threshold 0.01 met" "$T/o5"'
check 'grep -q "compared 0 channel(s) over 0 frame(s)" "$T/o5"'
"$OFM" validate "$T/nochan" --json >"$T/j5" 2>/dev/null; check '[ $? -eq 5 ]'
check "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[\"pass\"] is False and d[\"channels_compared\"] == 0' \"\$T/j5\""
# ofm compare likewise: no channel in common
"$OFM" compare "$T/demo/dynamic.c3d" "$T/demo/dynamic.c3d" 2>"$T/e6"; check '[ $? -eq 5 ]'
check 'grep -q "no OFM channel in common" "$T/e6"'
# a subject folder lacking the reference, a dangling link, an unreadable folder
mkdir -p "$T/gaps/NoRef" "$T/gaps/Empty"
cp "$T/demo/static.c3d" "$T/demo/dynamic.c3d" "$T/gaps/NoRef/"
ln -s "$T/does-not-exist" "$T/gaps/Gone"
echo "extra" >"$T/gaps/README.txt"
"$OFM" validate "$T/gaps" >"$T/o7" 2>"$T/e7"; check '[ $? -eq 3 ]'
check 'grep -q "gaps/NoRef/dynamic_processed.c3d: missing" "$T/e7"'
check 'grep -q "gaps/Empty: not a subject folder" "$T/e7"'
if [ "${OFM_TARGET:-}" = windows ]; then
  # Wine leaves a dangling Unix symlink out of a folder listing
  echo "skipped on Windows: the dangling link (Wine does not list a dangling Unix symlink)"
  check 'grep -q "1 FAILED" "$T/o7"'
else
  check 'grep -q "gaps/Gone: dangling link" "$T/e7"'
  check 'grep -q "2 FAILED" "$T/o7"'
fi
"$OFM" validate "$T/gaps/NoRef" >/dev/null 2>"$T/e8"; check '[ $? -eq 3 ]'
check 'grep -q "NoRef/dynamic_processed.c3d: missing" "$T/e8"'
if [ "$(id -u)" -ne 0 ]; then   # root reads every folder
  mkdir -p "$T/locked/S" && chmod 000 "$T/locked/S"
  "$OFM" validate "$T/locked" 2>"$T/e9"; check '[ $? -eq 3 ]'
  check 'grep -q "locked/S: cannot read the folder: Permission denied" "$T/e9"'
  chmod 755 "$T/locked/S"
fi
# a failed run leaves no --plot folder it created
"$OFM" validate "$T/gaps" --plot "$T/newplots" >/dev/null 2>&1; check '[ $? -eq 3 ]'
check '[ ! -e "$T/newplots" ]'
"$OFM" validate "$T/nowhere" --plot "$T/newplots2" >/dev/null 2>&1; check '[ $? -eq 3 ]'
check '[ ! -e "$T/newplots2" ]'

# ofm demo's folder validates against its known-truth reference (the
# imposed angles in Vicon's layout): 12 channels over the 110 frames of one
# stride; v1.0's hallux Z differs from the v1.1 truth (a constant 0: no
# NRMSE), which --max-nrmse does not let pass
"$OFM" validate "$T/demo" >"$T/o10" 2>"$T/e10"; check '[ $? -eq 0 ]'
check 'grep -q "compared 12 channel(s) over 110 frame(s)" "$T/o10"'
check 'grep -q "2 component(s) with a constant reference (no NRMSE) differ" "$T/o10"'
"$OFM" validate "$T/demo" --max-nrmse 0.01 >"$T/o11" 2>&1; check '[ $? -eq 1 ]'
check 'grep -q "threshold 0.01 EXCEEDED" "$T/o11"'
check "grep -q 'OFMReference' <(\"\$OFM\" c3d info \"\$T/demo/dynamic_processed.c3d\")"

if [ ! -f "$DEF/dynamic_processed.c3d" ]; then
  echo "cli_validate: shared data not found at $SHARED (set OFM_SHARED, or put the shared folder beside the checkout as ../shared): the Vicon comparison is skipped"
  [ $fail -eq 0 ] && exit 77; exit 1
fi

mkdir "$T/data"
ln -s "$DEF" "$T/data/Default"
"$OFM" validate "$T/data" > "$T/out.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^subject Default (205 frames)$" "$T/out.txt"'
for ch in RTIBA LTIBA RHFTBA LHFTBA RFFTBA LFFTBA RFFHFA LFFHFA RHXFFA LHXFFA RArchHeightIndex LArchHeightIndex \
          RPelvisAngles LPelvisAngles RHipAngles LHipAngles RKneeAngles LKneeAngles RAnkleAngles LAnkleAngles \
          RFootProgressAngles LFootProgressAngles RAbsAnkleAngle LAbsAnkleAngle; do
  check "grep -q '^  $ch ' \"\$T/out.txt\""
done
check 'grep -q "mean NRMSE" "$T/out.txt"'
# counts: 16 OFM channels (8 per side) and Plug-in Gait's 12 (6 per side)
# over the 205 frames of the trial
check 'grep -q "^  compared 28 channel(s) over 205 frame(s), 12 of them Plug-in Gait.s$" "$T/out.txt"'
check 'grep -q "^1 subject(s): compared 28 channel(s) over 205 frame(s)" "$T/out.txt"'
# the marker-diameter trap: Default stores 8 mm (the OFM's), its PiG ran
# with 14. The rule's 8 is used and said; the reference's bones show 14, so
# the knee/hip/ankle rows (degrees off) are shown but not judged, the
# pelvis (no diameter in it: float level) is judged
check 'grep -q "marker diameter 8 mm from PROCESSING:MarkerDiameter" "$T/out.txt"'
check 'grep -q "bones (KJC, AJC from KNE, ANK) imply 14.0 mm" "$T/out.txt"'
check 'grep -q "rerun with --pig-marker-diameter 14$" "$T/out.txt"'
check 'grep -q "^  RHipAngles .*(not judged)$" "$T/out.txt"'
check 'grep -q "^  LKneeAngles .*(not judged)$" "$T/out.txt"'
check '! grep -q "^  RPelvisAngles .*(not judged)" "$T/out.txt"'
check '! grep -q "^  RTIBA .*(not judged)" "$T/out.txt"'
check 'grep -q "Plug-in Gait rows of 1 subject(s) not judged" "$T/out.txt"'
# --pig off: the OFM's 16 alone, as before Plug-in Gait
"$OFM" validate "$T/data" --pig off > "$T/outoff.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^  compared 16 channel(s) over 205 frame(s)$" "$T/outoff.txt"'
check '! grep -q "HipAngles" "$T/outoff.txt"'
# with the diameter Vicon's PiG used, every PiG row matches Vicon at float
# level (achieved: angles 8.2e-6 deg, AbsAnkleAngle 4.7e-5; asserted 3e-5
# and 1e-4, test_pig_vicon's levels) and is judged
"$OFM" validate "$T/data" --pig-marker-diameter 14 --max-nrmse 1e-5 > "$T/out14.txt"; check '[ $? -eq 0 ]'
check 'grep -q "marker diameter 14 mm from PiGMarkerDiameter setting; it matches the reference" "$T/out14.txt"'
check '! grep -q "not judged" "$T/out14.txt"'
"$OFM" validate "$T/data" --pig-marker-diameter 14 --json > "$T/v14.json"; check '[ $? -eq 0 ]'
check "/usr/bin/python3 - \"\$T/v14.json\" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))['subjects'][0]
assert s['pig_channels'] == 12 and s['pig_check'] == 'agrees', s
assert s['pig_marker_diameter'] == 14 and s['pig_marker_diameter_from'] == 'PiGMarkerDiameter setting'
pig = [c for c in s['channels'] if c['model'] == 'PiG']
assert len(pig) == 12 and all(c['computed'] and c['judged'] for c in pig)
ang = max(k['max_abs'] for c in pig if 'AbsAnkle' not in c['name'] for k in c['components'])
absa = max(k['max_abs'] for c in pig if 'AbsAnkle' in c['name'] for k in c['components'])
assert all(k['frames'] == 205 for c in pig for k in c['components'])
assert ang < 3e-5 and absa < 1e-4, (ang, absa)
PY"
# a diameter the user gives is judged even when the bones disagree
"$OFM" validate "$T/data" --pig-marker-diameter 8 --max-nrmse 0.01 > "$T/out8.txt"; check '[ $? -eq 1 ]'
check 'grep -q "marker diameter 8 mm from PiGMarkerDiameter setting, but the reference.s own bones" "$T/out8.txt"'
check '! grep -q "(not judged)" "$T/out8.txt"'
check 'grep -q "threshold 0.01 EXCEEDED" "$T/out8.txt"'
# ofm compare's default list holds PiG's angles too
"$OFM" process --static "$DEF/static.c3d" --dynamic "$DEF/dynamic.c3d" --pig on \
  --pig-marker-diameter 14 -o "$T/p14.c3d" 2>/dev/null; check '[ $? -eq 0 ]'
"$OFM" compare "$T/p14.c3d" "$DEF/dynamic_processed.c3d" --json > "$T/c14.json"; check '[ $? -eq 0 ]'
check "/usr/bin/python3 - \"\$T/c14.json\" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
rows = d['channels']
names = {r['name'] for r in rows}
for b in ['PelvisAngles', 'HipAngles', 'KneeAngles', 'AnkleAngles', 'FootProgressAngles', 'AbsAnkleAngle']:
    for side in 'LR':
        assert side + b in names, (side + b, sorted(names))
pig = [r for r in rows if 'Angle' in r['name']]
assert max(r['max_abs'] for r in pig) < 1e-4, pig
PY"
# small RMSEs in scientific notation, never 0.0000 (Default: all < 1e-3 deg)
check '! grep -q " 0\.0000 " "$T/out.txt"'
check 'grep -q "^  RTIBA  *[0-9]\.[0-9]*e-0[5-9] " "$T/out.txt"'

# the folder itself may be the subject; the shared Default is openOFM's
# Data_Validate/Default as it is, with its extra files (static_processed.c3d,
# reference CSVs, a settings file): they are not read
"$OFM" validate "$DEF" > "$T/out2.txt"; check '[ $? -eq 0 ]'
check 'grep -q "^subject Default" "$T/out2.txt"'

# thresholds: the paper reports v1.0 NRMSE <= 0.0083 on healthy gait
"$OFM" validate "$T/data" --max-nrmse 0.01 >/dev/null; check '[ $? -eq 0 ]'
"$OFM" validate "$T/data" --max-nrmse 0 > "$T/out3.txt"; check '[ $? -eq 1 ]'
check 'grep -q "EXCEEDED" "$T/out3.txt"'

"$OFM" validate "$T/data" --json --max-nrmse 0.01 > "$T/v.json"; check '[ $? -eq 0 ]'
if [ -x /usr/bin/python3 ]; then
  /usr/bin/python3 - "$T/v.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
assert d["version"] == "1.0" and d["pass"] is True, d
s = d["subjects"][0]
assert s["name"] == "Default" and s["frames"] == 205
names = [c["name"] for c in s["channels"]]
for base in ["TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA"]:
    for side in "RL":
        assert side + base in names, (side + base, names)
for c in s["channels"]:
    assert c["computed"], c
    comps = c["components"]
    scalar = c["name"].endswith("ArchHeightIndex") or c["name"].endswith("AbsAnkleAngle")
    assert len(comps) == (1 if scalar else 3), c
    assert c["judged"] == (c["model"] == "OFM" or "Pelvis" in c["name"]), c
    for k in comps:
        assert k["frames"] == 205 and k["nrmse"] is not None, (c["name"], k)
        assert k["rmse"] <= k["max_abs"] + 1e-12
        if c["judged"]:
            assert k["nrmse"] < 0.01, (c["name"], k)
assert s["pig_check"] == "marker diameter" and s["pig_marker_diameter"] == 8, s
means = [k["nrmse"] for c in s["channels"] if c["judged"] for k in c["components"]]
assert abs(sum(means) / len(means) - s["mean_nrmse"]) < 1e-6 * max(1, s["mean_nrmse"]) + 1e-9
PY
fi

# figures
"$OFM" validate "$T/data" --plot "$T/fig" >/dev/null; check '[ $? -eq 0 ]'
check '[ -s "$T/fig/Default.svg" ]'
check '[ $(grep -c "<polyline" "$T/fig/Default.svg") -ge 60 ]'
check 'grep -q "HXFFA coronal  NRMSE R " "$T/fig/Default.svg"'
# Plug-in Gait's rows above the foot's: 5 rows x 3 planes, each panel with
# its four curves (ours and Vicon's, both sides) over the 205 frames, the
# rows the marker diameter moves marked not judged (*), the pelvis judged
cat > "$T/svg.py" <<'PY'
import re, sys
svg = open(sys.argv[1]).read()
titles = [(m.start(), m.group(1)) for m in re.finditer(r'font-weight="bold">([^<]*)</text>', svg)]
names = ["Pelvis", "Hip", "Knee", "Ankle", "Foot prog."]
planes = ["sagittal", "coronal", "transverse"]
found = {}
for i, (pos, t) in enumerate(titles):
    end = titles[i + 1][0] if i + 1 < len(titles) else len(svg)
    seg = svg[pos:end]
    for n in names:
        for p in planes:
            if t.startswith(n + " " + p + "  NRMSE R "):
                lines = re.findall(r'<polyline[^>]*points="([^"]*)"', seg)
                pts = [len(l.split()) for l in lines]
                found[(n, p)] = (t, pts)
assert len(found) == 15, sorted(found)
for (n, p), (t, pts) in found.items():
    assert len(pts) == 4 and min(pts) == 205, (n, p, pts)
    assert ("*" in t) == (n != "Pelvis"), t
assert svg.index("Pelvis sagittal") < svg.index("TIBA sagittal")
assert "not judged: another PiG marker diameter" in svg
PY
check '/usr/bin/python3 "$T/svg.py" "$T/fig/Default.svg"'
# --pig off: the OFM's figure alone, as before
"$OFM" validate "$T/data" --pig off --plot "$T/figoff" >/dev/null; check '[ $? -eq 0 ]'
check '[ $(grep -c "<polyline" "$T/figoff/Default.svg") -eq 60 ]'
check '! grep -q "Pelvis sagittal" "$T/figoff/Default.svg"'
if command -v rsvg-convert >/dev/null; then
  rsvg-convert "$T/fig/Default.svg" -o "$T/fig.png"; check '[ $? -eq 0 ] && [ -s "$T/fig.png" ]'
else
  echo "skipped: the figure rendered by rsvg-convert (no rsvg-convert on PATH: Debian librsvg2-bin)"
fi

# a figure never replaces a subject's trial (the SVG name links to it)
mkdir -p "$T/fig2"
ln -s "$T/data/Default/dynamic.c3d" "$T/fig2/Default.svg"
"$OFM" validate "$T/data" --plot "$T/fig2" >/dev/null 2>"$T/errp"; check '[ $? -eq 2 ]'
check 'grep -q "refusing to write .*fig2/Default.svg: it is the same file as input .*dynamic.c3d" "$T/errp"'
check 'cmp -s "$T/data/Default/dynamic.c3d" "$DEF/dynamic.c3d"'

# a broken subject fails with its name and a format error, others still run
mkdir -p "$T/data/Broken"
echo "not a c3d" > "$T/data/Broken/static.c3d"
cp "$DEF/dynamic.c3d" "$DEF/dynamic_processed.c3d" "$T/data/Broken/"
"$OFM" validate "$T/data" > "$T/out4.txt" 2>"$T/err4"; check '[ $? -eq 4 ]'
check 'grep -q "Broken" "$T/err4"'
check 'grep -q "^subject Default (205 frames)$" "$T/out4.txt"'

# the settings' markers: map reads the walking trial too, as the static (a
# walk whose LASI and RTHI carry other names: before, only the static was
# read with it and the walk lacked its pelvis markers): the plain subject's
# numbers, line for line
mkdir -p "$T/named/Default"
printf 'markers:\n  Hueft_L: LASI\n  Oberschenkel_R: RTHI\n' > "$T/rev.yml"
printf 'markers:\n  LASI: Hueft_L\n  RTHI: Oberschenkel_R\n' > "$T/fwd.yml"
ln -s "$DEF/static.c3d" "$T/named/Default/static.c3d"
ln -s "$DEF/dynamic_processed.c3d" "$T/named/Default/dynamic_processed.c3d"
"$OFM" events "$DEF/dynamic.c3d" -o "$T/named/Default/dynamic.c3d" --settings "$T/rev.yml" \
  >/dev/null 2>&1; check '[ $? -eq 0 ]'
check '! "$OFM" c3d info "$T/named/Default/dynamic.c3d" | grep -qw LASI'
"$OFM" validate "$T/named" --settings "$T/fwd.yml" > "$T/outn.txt" 2>/dev/null; check '[ $? -eq 0 ]'
"$OFM" validate "$T/data" --settings "$T/fwd.yml" > "$T/outp.txt" 2>/dev/null
check 'grep "^  [LR]" "$T/outn.txt" > "$T/n.rows" && grep "^  [LR]" "$T/outp.txt" | grep -v Broken > "$T/p.rows" && [ -s "$T/n.rows" ] && cmp -s "$T/n.rows" "$T/p.rows"'

exit $fail
