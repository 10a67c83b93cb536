#!/bin/bash
# cli_settings.sh — where subject values come from (docs/settings.md):
# Vicon .mp subject files (--subject), settings.yml read as PyYAML reads it
# (y/n strings, "..." document end, names openOFM carries that the model
# does not use), several --settings merged in order, and the precedence
# flags > settings files > subject file > C3D PROCESSING. Trials from
# `ofm demo`; the real .mp of the shared c3d.org sample when present.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
SRC=${OFM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
SHARED=${OFM_SHARED:-$SRC/../shared}
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-settings.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
hasnt() { if grep -qF -- "$2" "$1"; then bad "${3:-$1} has '$2'"; else ok; fi; }
lines() { local n; n=$(grep -cF -- "$2" "$1"); [ "$n" -eq "$3" ] && ok || bad "$1: '$2' $n times, wanted $3"; }

run 0 "$OFM" demo d --model 1.0 --cycles 1
S=d/static.c3d
# the demo's static trial says MarkerDiameter 14 and L/RKneeWidth 96 in PROCESSING
run 0 "$OFM" static "$S" -o c3d.calib
has c3d.calib "settings.LKneeWidth = 96"; has c3d.calib "settings.MarkerDiameter = 14"

# ---- .mp subject files -----------------------------------------------------------
printf '{* a Vicon subject file,\r\n   comments may span lines *}\r\n$Bodymass = 66.2 \r\n$LKneeWidth = 97 {* mm *}\r\n$RKneeWidth=101\r\n$RAsisTrocanterDistance = 75\r\n$Offsets = {1, 2,\r\n  3}\r\n$Height = 1890\r\n' >subj.mp
run 0 "$OFM" static "$S" -o mp.calib --subject subj.mp
has mp.calib "settings.LKneeWidth = 97" "the subject file over PROCESSING"
has mp.calib "settings.RKneeWidth = 101"
has mp.calib "settings.RAsisTrocDist = 75" "Vicon's RAsisTrocanterDistance"
has mp.calib "settings.MarkerDiameter = 14" "PROCESSING where the subject file is silent"
# names the model does not use: one note, once (Bodymass and Height are
# Plug-in Gait's subject values now, so not in it)
has err "note: subj.mp: not used by the model: Offsets"
grep -q "Bodymass" err && bad "Bodymass noted as unused" || ok
lines err "not used by the model" 1
printf '$LKneeWidth = {1, 2}\n' >vec.mp
run 4 "$OFM" static "$S" -o x --subject vec.mp;  has err "vec.mp:1: \$LKneeWidth is a vector"
printf '$LKneeWidth = wide\n' >word.mp
run 4 "$OFM" static "$S" -o x --subject word.mp; has err "word.mp:1: LKneeWidth: 'wide' is not a number"
printf '{* not closed\n$LKneeWidth = 90\n' >open.mp
run 4 "$OFM" static "$S" -o x --subject open.mp; has err "open.mp:1: comment '{*' not closed"
printf 'LKneeWidth 90\n' >syntax.mp
run 4 "$OFM" static "$S" -o x --subject syntax.mp; has err "syntax.mp:1: expected '=' after"
run 3 "$OFM" static "$S" -o x --subject nosuch.mp; has err "nosuch.mp: cannot open: No such file"
[ -e x ] && bad "a bad subject file wrote a calibration" || ok

MP=$SHARED/data/c3d/c3d.org/sample_09/42798.mp
if [ -f "$MP" ]; then
    run 0 "$OFM" static "$S" -o real.calib --subject "$MP"
    has real.calib "settings.LLegLength = 1040"; has real.calib "settings.RKneeWidth = 101"
    has real.calib "settings.LAnkleWidth = 71"; has real.calib "settings.InterAsisDistance = 230"
    has real.calib "settings.LAsisTrocDist = 75"; has real.calib "settings.RTibialTorsion = -26"
    grep -q "not used by the model" err && bad "42798.mp: a value noted as unused" || ok
    # its RStaticPlantFlex (-3.75) cannot be radians, PROCESSING's unit: said once
    has err "RStaticPlantFlex = -3.75463 is more than 90 degrees as radians"
else
    echo "cli_settings: $MP not found (set OFM_SHARED, or put the shared folder beside the checkout as ../shared): the real .mp check is skipped"
fi

# ---- settings.yml as PyYAML reads it ------------------------------------------------
printf 'subject_params:\n  Bodymass: 70\n  Height: 1800\n  LKneeWidth: 90\nprocessing:\n  LHindFootFlat: yes\n...\n# a comment after the end\n\n' >a.yml
run 0 "$OFM" static "$S" -o a.calib --settings a.yml
has a.calib "settings.LKneeWidth = 90"; has a.calib "settings.LHindFootFlat = 1"
grep -q "not used by the model" err && bad "a.yml: Bodymass, Height noted as unused" || ok
printf 'processing:\n  LHindFootFlat: y\n' >y.yml
run 4 "$OFM" static "$S" -o x --settings y.yml
has err "y.yml:2: LHindFootFlat: 'y' is not"; has err "y and n are strings"
printf 'processing:\n  RUseFloorFF: N\n' >n.yml
run 4 "$OFM" static "$S" -o x --settings n.yml; has err "'N' is not"
printf 'subject_params:\n  LKneeWidth: 90\n...\nprocessing:\n  LHindFootFlat: true\n' >two.yml
run 4 "$OFM" static "$S" -o x --settings two.yml; has err "two.yml:4: text after the document end"
printf 'subject_params:\n  Bodymas: 70\n' >typo.yml
run 4 "$OFM" static "$S" -o x --settings typo.yml; has err "unknown subject value 'Bodymas'"

# ---- several --settings: merged in order, the later file wins ------------------
printf 'subject_params:\n  LKneeWidth: 91\n  RKneeWidth: 92\n' >s1.yml
printf 'subject_params:\n  LKneeWidth: 81\n' >s2.yml
run 0 "$OFM" static "$S" -o m12.calib --settings s1.yml --settings s2.yml
has m12.calib "settings.LKneeWidth = 81" "the later --settings"
has m12.calib "settings.RKneeWidth = 92" "a value only the first file sets"
run 0 "$OFM" static "$S" -o m21.calib --settings=s2.yml --settings=s1.yml
has m21.calib "settings.LKneeWidth = 91"

# ---- precedence: flags > settings files > subject file > C3D, in any order ---------
run 0 "$OFM" static "$S" -o p1.calib --subject subj.mp --settings s2.yml
has p1.calib "settings.LKneeWidth = 81" "--settings over --subject"
has p1.calib "settings.RKneeWidth = 101" "--subject where the settings file is silent"
run 0 "$OFM" static "$S" -o p2.calib --settings s2.yml --subject subj.mp
cmp -s p1.calib p2.calib && ok || bad "the order of --settings and --subject matters"
run 0 "$OFM" static "$S" -o p3.calib --set LKneeWidth=70 --subject subj.mp --settings s2.yml
has p3.calib "settings.LKneeWidth = 70" "a flag over every file"
run 0 "$OFM" static "$S" -o p4.calib --subject subj.mp --settings s2.yml --set LKneeWidth=70
cmp -s p3.calib p4.calib && ok || bad "the order of a flag and the files matters"

echo "cli_settings: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
