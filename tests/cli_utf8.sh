#!/bin/bash
# cli_utf8.sh — a session folder named "Pätient_Ørsted" (UTF-8, non-ASCII)
# works in every command: the paths reach the files through the platform
# module (on Windows the wide-character API; run with OFM_CLI naming a
# wrapper of ofm.exe under Wine, as tests/windows_check.sh does).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
DEF=$SHARED/data/openofm/Default
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export LC_ALL=C.UTF-8

P="$T/Pätient_Ørsted"
mkdir -p "$P"
# demo writes its synthetic session there (no shared data needed)
"$OFM" demo "$P/démo" --version 1.0 >/dev/null 2>"$T/err"; check '[ $? -eq 0 ]'
check '[ -f "$P/démo/static.c3d" ] && [ -f "$P/démo/dynamic-v1.0.csv" ]'

[ -f "$DEF/static.c3d" ] || { echo "shared data not found: Default cases skipped"; exit $fail; }
cp "$DEF/static.c3d" "$P/stätic.c3d"
cp "$DEF/dynamic.c3d" "$P/dynämic.c3d"
# c3d
"$OFM" c3d info "$P/dynämic.c3d" > "$T/info.txt"; check '[ $? -eq 0 ] && grep -q RHEE "$T/info.txt"'
"$OFM" c3d export "$P/dynämic.c3d" -o "$P/märkers.csv"; check '[ $? -eq 0 ] && [ -s "$P/märkers.csv" ]'
"$OFM" c3d copy "$P/dynämic.c3d" "$P/cöpy.c3d"; check '[ $? -eq 0 ] && [ -s "$P/cöpy.c3d" ]'
# model
"$OFM" static "$P/stätic.c3d" -o "$P/calïb.txt"; check '[ $? -eq 0 ] && [ -s "$P/calïb.txt" ]'
"$OFM" dynamic "$P/dynämic.c3d" --calib "$P/calïb.txt" -o "$P/öut.c3d" --csv "$P/öut.csv"
check '[ $? -eq 0 ] && [ -s "$P/öut.c3d" ] && [ -s "$P/öut.csv" ]'
"$OFM" process --static "$P/stätic.c3d" --dynamic "$P/dynämic.c3d" -o "$P/pröcessed.c3d" \
  --csv "$P/pröcessed.csv" --calib-out "$P/calïb2.txt"
check '[ $? -eq 0 ] && [ -s "$P/pröcessed.c3d" ] && [ -s "$P/calïb2.txt" ]'
check 'cmp -s "$P/öut.csv" "$P/pröcessed.csv"'
"$OFM" compare "$P/öut.c3d" "$P/pröcessed.c3d" > "$T/cmp.txt"; check '[ $? -eq 0 ]'
"$OFM" plot "$P/pröcessed.c3d" -o "$P/plöt.svg"; check '[ $? -eq 0 ] && grep -q "<svg" "$P/plöt.svg"'
"$OFM" events "$P/pröcessed.c3d" -o "$P/evënts.c3d" >/dev/null; check '[ $? -eq 0 ] && [ -s "$P/evënts.c3d" ]'
"$OFM" cycles "$P/evënts.c3d" -o "$P/cÿcles.csv" >/dev/null 2>"$T/err"
check '[ $? -eq 0 ] && [ -s "$P/cÿcles.csv" ]'
"$OFM" norms build "$P/evënts.c3d" -o "$P/bänd.csv" >/dev/null 2>"$T/err"
check '[ $? -eq 0 ] && [ -s "$P/bänd.csv" ]'
"$OFM" report "$P/evënts.c3d" -o "$P/repört.html" --norms "$P/bänd.csv" >/dev/null 2>"$T/err"
check '[ $? -eq 0 ] && grep -q "<html" "$P/repört.html"'
# validate: a subject folder named in UTF-8
S="$T/Dätä/Pätient_Ørsted"
mkdir -p "$S"
cp "$DEF/static.c3d" "$DEF/dynamic.c3d" "$DEF/dynamic_processed.c3d" "$S/"
"$OFM" validate "$T/Dätä" > "$T/val.txt" 2>"$T/err"; rc=$?
check '[ $rc -eq 0 ] || [ $rc -eq 1 ]'
check 'grep -q "Pätient_Ørsted" "$T/val.txt"'
# batch over the tree: the session folder is found and processed
B="$T/Läb/Pätient_Ørsted/Séssion 1"
mkdir -p "$B"
cp "$DEF/static.c3d" "$B/Pätient_static.c3d"
cp "$DEF/dynamic.c3d" "$B/Wälk 01.c3d"
"$OFM" batch "$T/Läb" -q -j 2 > "$T/batch.txt" 2>&1; check '[ $? -eq 0 ]'
check '[ -s "$B/Wälk 01.ofm.c3d" ]'
# nothing left behind
check '[ -z "$(find "$T" -name "*.tmp*")" ]'
exit $fail
