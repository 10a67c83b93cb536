#!/bin/bash
# cli_events.sh — `ofm events`: keeping the lab's events, detecting with
# --replace, Nexus's layout in the output, every other group kept, errors.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:-./build/ofm}
case "$OFM" in /*) ;; *) OFM=$PWD/$OFM ;; esac
SHARED=${OFM_SHARED:-${OFM_SOURCE_DIR:-.}/../shared}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

"$OFM" events >/dev/null 2>&1; check '[ $? -eq 2 ]'
"$OFM" events --help | grep -q 'usage: ofm events'; check '[ $? -eq 0 ]'
"$OFM" events x.c3d --method psychic 2>"$T/err"; check '[ $? -eq 2 ]'
check 'grep -q "auto, kinematic, force or zeni" "$T/err"'
"$OFM" events /nonexistent.c3d 2>/dev/null; check '[ $? -eq 3 ]'

# header events whose times EVENT:TIMES cannot hold (-5e8 s) are no events:
# kept events written into the EVENT group read back (found by fuzz_events)
H=${OFM_SOURCE_DIR:-.}/fuzz/corpus/fuzz_events/header_event_huge_time.c3d
if [ -f "$H" ]; then
  "$OFM" events "$H" -o "$T/h1.c3d" >/dev/null 2>&1; check '[ $? -eq 0 ]'
  "$OFM" events "$T/h1.c3d" -o "$T/h2.c3d" >/dev/null 2>"$T/err"; check '[ $? -eq 0 ]'
  check '! grep -q "not a time" "$T/err"'
fi

S=$SHARED/data/c3d/c3d.org/sample_09/PlugInC3D.c3d
[ -f "$S" ] || { echo "sample_09 not found (set OFM_SHARED or put the shared folder beside the checkout): skipped"; [ $fail -eq 0 ] && exit 77; exit 1; }

# the lab's events are kept, as the file has them
"$OFM" events "$S" -o "$T/kept.c3d" >"$T/kept.txt" 2>"$T/err"; check '[ $? -eq 0 ]'
check 'grep -q "8 of the trial.s kept" "$T/err"'
check '[ $(grep -c " file$" "$T/kept.txt") -eq 8 ]'
"$OFM" c3d info "$S" >"$T/in.info"; "$OFM" c3d info "$T/kept.c3d" >"$T/out.info"
check 'diff <(grep -A8 "trial events" "$T/in.info") <(grep -A8 "trial events" "$T/out.info")'
# every group and parameter kept
check 'diff <(grep -A20 "^groups" "$T/in.info") <(grep -A20 "^groups" "$T/out.info")'

# --replace: detected; JSON parses; force-only finds the two plate contacts
"$OFM" events "$S" --replace --method force --json -o "$T/force.c3d" >"$T/force.json" 2>/dev/null
check '[ $? -eq 0 ]'
check '/usr/bin/python3 -c "import json,sys; e=json.load(open(sys.argv[1])); assert len(e)==4 and all(x[\"source\"]==\"force\" for x in e)" "$T/force.json"'
check '[ $("$OFM" c3d info "$T/force.c3d" | grep -c "Foot ") -eq 4 ]'
# the written events read back the same (frames and labels)
"$OFM" events "$T/force.c3d" --json >"$T/back.json" 2>/dev/null
check '/usr/bin/python3 -c "import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); assert [(x[\"context\"],x[\"label\"],x[\"frame\"]) for x in a]==[(x[\"context\"],x[\"label\"],x[\"frame\"]) for x in b]" "$T/force.json" "$T/back.json"'

# a trial without plates: force fails with a message, exit 5, no output
"$OFM" events "$SHARED/data/openofm/Default/dynamic.c3d" --method force -o "$T/no.c3d" 2>"$T/err"
check '[ $? -eq 5 ]'
check 'grep -q "no force plates" "$T/err"'
check '[ ! -e "$T/no.c3d" ]'
# never overwrite the input
cp "$S" "$T/in.c3d"
"$OFM" events "$T/in.c3d" -o "$T/in.c3d" 2>/dev/null; check '[ $? -eq 2 ]'
check 'cmp -s "$S" "$T/in.c3d"'

# process / batch: the walking trial's events go to the output; a trial
# without any gets detected ones, said on stderr; --events keep|detect|none
D=$SHARED/data/openofm/Default
"$OFM" process --static "$D/static.c3d" --dynamic "$D/dynamic.c3d" -o "$T/p.c3d" 2>"$T/err"
check '[ $? -eq 0 ]'
check 'grep -q "no events in the trial: detected" "$T/err"'
check '[ $("$OFM" events "$T/p.c3d" 2>/dev/null | grep -c " file$") -ge 4 ]'
# (stderr: nothing about events; Plug-in Gait's one line on its marker
# diameter is all)
"$OFM" process --static "$D/static.c3d" --dynamic "$D/dynamic.c3d" -o "$T/k.c3d" --events keep 2>"$T/err"
check '[ $? -eq 0 ] && ! grep -v "Plug-in Gait: marker diameter" "$T/err"'
check '"$OFM" c3d info "$T/k.c3d" | grep -q "trial events:   0"'
"$OFM" process --static "$D/static.c3d" --dynamic "$T/p.c3d" -o "$T/n.c3d" --events none 2>/dev/null
check '[ $? -eq 0 ]'
check '"$OFM" c3d info "$T/n.c3d" | grep -q "trial events:   0"'
# the events of a trial that has them are copied as they are
"$OFM" process --static "$D/static.c3d" --dynamic "$T/p.c3d" -o "$T/c.c3d" 2>"$T/err"
check '! grep -v "Plug-in Gait: marker diameter" "$T/err"'
check 'diff <("$OFM" events "$T/p.c3d" 2>/dev/null) <("$OFM" events "$T/c.c3d" 2>/dev/null)'
"$OFM" process --static "$D/static.c3d" --dynamic "$D/dynamic.c3d" -o "$T/x.c3d" --events maybe 2>"$T/err"
check '[ $? -eq 2 ] && grep -q "keep, detect or none" "$T/err" && [ ! -e "$T/x.c3d" ]'
mkdir -p "$T/tree/s1"; cp "$D/static.c3d" "$D/dynamic.c3d" "$T/tree/s1/"
"$OFM" batch "$T/tree" -j 1 >/dev/null 2>"$T/err"; check '[ $? -eq 0 ]'
check 'grep -q "gait events: [0-9]* detected in 1 trial" "$T/err"'
check '[ $("$OFM" events "$T/tree/s1/dynamic.ofm.c3d" 2>/dev/null | grep -c " file$") -ge 4 ]'
"$OFM" batch "$T/tree" -j 1 --events none >/dev/null 2>"$T/err"; check '[ $? -eq 0 ]'
check '"$OFM" c3d info "$T/tree/s1/dynamic.ofm.c3d" | grep -q "trial events:   0"'
exit $fail
