#!/bin/bash
# cli_options.sh — the GNU option conventions every command follows
# (src/cli/cli_opt.h): --opt=value, "--" ends options, bundled short flags,
# options after operands, case-insensitive enumerations, --version alone
# (program) vs --version 1.0|1.1 (model alias of --model), ofm help CMD.
# Needs no shared data: the trials come from `ofm demo`.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-options.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
same() { if cmp -s "$1" "$2"; then ok; else bad "${3:-$1 and $2 differ}"; fi; }
differ() { if cmp -s "$1" "$2"; then bad "${3:-$1 and $2 are the same}"; else ok; fi; }

ver=$("$OFM" --version)
case $ver in "ofm "[0-9]*) ok ;; *) bad "ofm --version printed '$ver'" ;; esac

# ---- --version alone: the program's version, for every command -----------------
for cmd in static dynamic process demo validate compare plot batch c3d; do
    run 0 "$OFM" $cmd --version
    if [ "$(cat out)" = "$ver" ]; then ok; else bad "ofm $cmd --version printed '$(cat out)'"; fi
done
run 0 "$OFM" c3d info --version; has out "$ver" "c3d info --version"

# ---- ofm help CMD = ofm CMD --help -----------------------------------------------
for cmd in static dynamic process demo validate compare plot batch c3d; do
    "$OFM" help $cmd >help1 2>&1; r1=$?
    "$OFM" $cmd --help >help2 2>&1
    [ $r1 -eq 0 ] && ok || bad "ofm help $cmd exit $r1"
    same help1 help2 "ofm help $cmd differs from ofm $cmd --help"
    has help1 "usage: ofm $cmd" "ofm help $cmd"
done
run 2 "$OFM" help nosuch; has err "unknown command 'nosuch'"
# every help text names the program version flag or --help, and the model ones --model
for cmd in static dynamic process validate batch demo plot; do
    "$OFM" $cmd --help >h 2>&1; has h "--model" "ofm $cmd --help"
done

# ---- trials to work on ----------------------------------------------------------
run 0 "$OFM" demo d --model 1.0 --cycles 1
S=d/static.c3d D=d/dynamic.c3d

# ---- --opt=value, options before / after operands, "--" ------------------------
run 0 "$OFM" static "$S" -o c.ref
run 0 "$OFM" static "$S" --output=c.eq;   same c.ref c.eq "--output=FILE"
run 0 "$OFM" static -o c.perm "$S";       same c.ref c.perm "-o before the operand"
run 0 "$OFM" static -oc.glued "$S";       same c.ref c.glued "-oFILE"
run 0 "$OFM" static --out c.abbr "$S";    same c.ref c.abbr "--out (prefix of --output)"
cp "$S" ./-static.c3d
run 2 "$OFM" static -static.c3d -o c.dash    # an option, unknown
has err "unknown option"
run 0 "$OFM" static -o c.dash -- -static.c3d; same c.ref c.dash "-- ends the options"
run 0 "$OFM" static --marker-diameter=20 "$S" -o c.md20
has c.md20 "settings.MarkerDiameter = 20" "--marker-diameter=20"
run 0 "$OFM" dynamic "$D" --calib=c.ref --output=w.c3d --csv=w.csv
[ -s w.c3d ] && [ -s w.csv ] && ok || bad "dynamic --calib= --output= --csv="
run 0 "$OFM" process --static="$S" --dynamic="$D" -o p.c3d
run 0 "$OFM" compare --channels=LHFTBA w.c3d p.c3d;  has out "LHFTBA"
run 0 "$OFM" plot w.c3d --output=w.svg --side=left --model=1.0; [ -s w.svg ] && ok || bad "plot --output="

# the CSV: a scalar channel is the one column NAME (docs/outputs.md)
head -1 w.csv | tr ',' '\n' >w.cols
grep -qx "LArchHeightIndex" w.cols && grep -qx "RArchHeightIndex" w.cols && ok || bad "CSV lacks the column LArchHeightIndex"
grep -q "ArchHeightIndex_" w.cols && bad "CSV still has ArchHeightIndex_X/_Y/_Z" || ok
grep -qx "LHFTBA_X" w.cols && ok || bad "CSV lacks LHFTBA_X"
# every row has as many cells as the header
awk -F, 'NR==1{n=NF} NF!=n{bad=1} END{exit bad}' w.csv && ok || bad "CSV rows and header differ in width"

# ---- the model version: --model, --version VALUE alias, --version alone ---------
run 0 "$OFM" static "$S" -o c11a --model 1.1;      has c11a "version = 1.1"
run 0 "$OFM" static "$S" -o c11b --version 1.1;    same c11a c11b "--version 1.1 = --model 1.1"
run 0 "$OFM" static "$S" -o c11c --version=1.1;    same c11a c11c "--version=1.1 = --model 1.1"
run 0 "$OFM" static "$S" -o c11d --model=1.1;      same c11a c11d "--model=1.1"
run 2 "$OFM" static "$S" -o cx --model 2.0;        has err "--model: '2.0' is not 1.0 or 1.1"
run 2 "$OFM" static "$S" -o cx --version 2.0;      has err "--version: '2.0' is not 1.0 or 1.1"
absent cx "a bad --model wrote the calibration"
run 0 "$OFM" static "$S" -o cv --version;          has out "$ver"
absent cv "--version alone ran the command"
run 2 "$OFM" dynamic "$D" --calib c.ref -o w11.c3d --model 1.1; has err "--model 1.1 differs"
run 0 "$OFM" demo d11 --version 1.1 --cycles 1
[ -e d11/dynamic-v1.1.c3d ] && [ ! -e d11/dynamic-v1.0.c3d ] && ok || bad "demo --version 1.1"
run 0 "$OFM" demo dboth --model BOTH --cycles 1
[ -e dboth/dynamic-v1.1.c3d ] && [ -e dboth/dynamic-v1.0.c3d ] && ok || bad "demo --model BOTH"

# ---- case-insensitive enumerations (docs/settings.md) ---------------------------
run 0 "$OFM" static "$S" -o hf.l --hindfoot-flat L
run 0 "$OFM" static "$S" -o hf.left --hindfoot-flat Left;  same hf.l hf.left "--hindfoot-flat Left"
run 0 "$OFM" static "$S" -o hf.up --hindfoot-flat=LEFT;    same hf.l hf.up "--hindfoot-flat=LEFT"
has hf.l "settings.LHindFootFlat = 1"; has hf.l "settings.RHindFootFlat = 0"
differ hf.l c.ref "--hindfoot-flat L changed nothing"
run 0 "$OFM" static "$S" -o ff.both --use-floor-ff both
run 0 "$OFM" static "$S" -o ff.up --use-floor-ff BOTH;     same ff.both ff.up "--use-floor-ff BOTH"
has ff.both "settings.RUseFloorFF = 1"
run 0 "$OFM" static "$S" -o ff.None --use-floor-ff None;   same c.ref ff.None "--use-floor-ff None"
run 2 "$OFM" static "$S" -o hx --hindfoot-flat lft;        has err "'lft' is not L, R, both or none"
run 0 "$OFM" plot w.c3d -o side1.svg --side l
run 0 "$OFM" plot w.c3d -o side2.svg --side LEFT;          same side1.svg side2.svg "plot --side LEFT"
run 0 "$OFM" demo dx --direction -y --cycles 1 --model 1.0
run 0 "$OFM" demo dY --direction -Y --cycles 1 --model 1.0
same dx/dynamic.c3d dY/dynamic.c3d "demo --direction -y"
differ dx/dynamic.c3d d/dynamic.c3d "--direction -y changed nothing"

# ---- bundled short flags and -jN -----------------------------------------------
mkdir -p tree/s1 && cp "$S" tree/s1/static.c3d && cp "$D" tree/s1/walk.c3d
run 0 "$OFM" batch -q -n tree; cp out plan.sep
run 0 "$OFM" batch -qn tree;   same plan.sep out "-qn differs from -q -n"
run 0 "$OFM" batch -nq tree;   same plan.sep out "-nq differs from -q -n"
has plan.sep "walk.c3d" "batch -n"
absent tree/s1/walk.ofm.c3d "-n processed"
run 0 "$OFM" batch tree -qj1;  [ -s tree/s1/walk.ofm.c3d ] && ok || bad "batch tree -qj1"
run 0 "$OFM" batch -qu --jobs=1 tree
run 2 "$OFM" batch -qz tree;   has err "unknown option '-z'"

# ---- messages -------------------------------------------------------------------
run 2 "$OFM" compare --json=1 a b;  has err "--json takes no value"
run 2 "$OFM" static --s x;          has err "ambiguous option '--s'"
run 2 "$OFM" static "$S" --output;  has err "--output needs a value"
run 2 "$OFM" static "$S" -o "";     has err "-o needs a value"
run 2 "$OFM" c3d info --bogus "$S"; has err "unknown option '--bogus'"
run 0 "$OFM" c3d info "$S" --json;  has out '"frames"'
run 0 "$OFM" c3d export --output=e.csv "$S"; [ -s e.csv ] && ok || bad "c3d export --output="

echo "cli_options: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
