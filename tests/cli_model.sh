#!/bin/bash
# cli_model.sh — `ofm static`, `ofm dynamic`, `ofm process` from the shell:
# help texts, usage errors, refusing to overwrite inputs, and (with the
# shared Default data) full runs.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh" # the shared checks (before any cd)
OFM=${OFM_CLI:?OFM_CLI must name the ofm program}
case $OFM in /*) ;; *) OFM=$PWD/$OFM ;; esac
SRC=${OFM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
SHARED=${OFM_SHARED:-$SRC/../shared}
T=$(mktemp -d "${TMPDIR:-/tmp}/ofm-cli-model.XXXXXX")
trap 'rm -rf "$T"' EXIT
RUN_DIR=$T # run() leaves out and err there


# run WANT_RC cmd...: run, keep stdout/stderr in $T/out, $T/err
# has FILE TEXT [why]: FILE contains the fixed string TEXT
one_line() {
    if [ "$(wc -l <"$T/err")" -eq 1 ]; then ok; else bad "stderr is not one line:"; cat "$T/err" >&2; fi
}

# ---- help texts list every option -------------------------------------------
common_opts="--settings --model --version --set --hindfoot-flat --use-floor-ff
  --marker-diameter --no-replace4 --single-tibia --new-hindfoot-flat --new-hallux"
run 0 "$OFM" static --help
has "$T/out" "usage: ofm static" "static --help"
for o in -o --c3d $common_opts; do has "$T/out" -- "$o" "static --help"; done
run 0 "$OFM" dynamic -h
has "$T/out" "usage: ofm dynamic"
for o in --calib -o --csv $common_opts; do has "$T/out" "$o" "dynamic --help"; done
run 0 "$OFM" process --help
has "$T/out" "usage: ofm process"
for o in --static --dynamic -o --csv --calib-out $common_opts; do has "$T/out" "$o" "process --help"; done

# ---- usage errors: exit 2 with one line naming the problem -------------------
printf 'not really a c3d' >"$T/in.c3d"
cp "$T/in.c3d" "$T/in.orig"
run 2 "$OFM" static
has "$T/err" "usage: ofm static"
run 2 "$OFM" static "$T/in.c3d";                   one_line; has "$T/err" "ofm static: missing -o"
run 2 "$OFM" static -o "$T/x.calib";               one_line; has "$T/err" "missing the static trial"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --bogus; one_line; has "$T/err" "unknown option '--bogus'"
run 2 "$OFM" static "$T/in.c3d" "$T/in2.c3d" -o "$T/x.calib"; has "$T/err" "unexpected argument"
run 2 "$OFM" static "$T/in.c3d" -o;                has "$T/err" "-o needs a value"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --version 2.0; one_line; has "$T/err" "--version: '2.0'"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --set MarkerDiametr=8
has "$T/err" "unknown setting 'MarkerDiametr' (did you mean 'MarkerDiameter'?)"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --set RKneeWidth;   has "$T/err" "NAME=VALUE"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --set RKneeWidth=wide; has "$T/err" "RKneeWidth: 'wide' is not a number"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --hindfoot-flat left-ish; has "$T/err" "--hindfoot-flat"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --use-floor-ff 3; has "$T/err" "--use-floor-ff"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --marker-diameter -8; has "$T/err" "--marker-diameter"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --settings;  has "$T/err" "--settings needs a value"
run 2 "$OFM" dynamic "$T/in.c3d" -o "$T/o.c3d";    one_line; has "$T/err" "missing --calib"
run 2 "$OFM" dynamic "$T/in.c3d" --calib "$T/x.calib"; has "$T/err" "missing -o"
run 2 "$OFM" dynamic "$T/in.c3d" --calib a --calib b -o "$T/o.c3d"; has "$T/err" "--calib given twice"
run 2 "$OFM" process --static "$T/in.c3d" -o "$T/o.c3d"; one_line; has "$T/err" "missing --dynamic"
run 2 "$OFM" process "$T/in.c3d" -o "$T/o.c3d";    has "$T/err" "unexpected argument"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --csv "$T/x.csv"; has "$T/err" "unknown option '--csv'"

# a bad settings file: exit 4, file:line and the key
printf 'subject_params:\n  MarkerDiameter: 8\n  KneeWidht: 9\n' >"$T/bad.yml"
run 4 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --settings "$T/bad.yml"
one_line; has "$T/err" "bad.yml:3: unknown subject value 'KneeWidht'"
run 3 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --settings "$T/none.yml"; has "$T/err" "none.yml"

# ---- never overwrite an input -------------------------------------------------
mkdir -p "$T/sub"
ln -s "$T/in.c3d" "$T/link.c3d"
ln "$T/in.c3d" "$T/hard.c3d"
for out in "$T/in.c3d" "$T/sub/../in.c3d" "$T/link.c3d" "$T/hard.c3d"; do
    run 2 "$OFM" static "$T/in.c3d" -o "$out"
    one_line; has "$T/err" "refusing to write $out: it is the same file as input $T/in.c3d"
done
(cd "$T" && "$OFM" static in.c3d -o ./sub/../in.c3d >/dev/null 2>&1); rc=$?
[ $rc -eq 2 ] && ok || bad "relative path to the input not refused (exit $rc)"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --c3d "$T/in.c3d";   has "$T/err" "refusing to write $T/in.c3d"
run 2 "$OFM" static "$T/in.c3d" -o "$T/x.calib" --c3d "$T/x.calib"; has "$T/err" "same file"
run 2 "$OFM" dynamic "$T/in.c3d" --calib "$T/cal" -o "$T/cal";       has "$T/err" "same file as input $T/cal"
run 2 "$OFM" dynamic "$T/in.c3d" --calib "$T/cal" -o "$T/o.c3d" --csv "$T/in.c3d"; has "$T/err" "refusing to write $T/in.c3d"
run 2 "$OFM" process --static "$T/in.c3d" --dynamic "$T/d.c3d" -o "$T/d.c3d"; has "$T/err" "same file as input $T/d.c3d"
run 2 "$OFM" process --static "$T/in.c3d" --dynamic "$T/d.c3d" -o "$T/o.c3d" --calib-out "$T/in.c3d"; has "$T/err" "refusing"
printf 'subject_params:\n  MarkerDiameter: 8\n' >"$T/s.yml"
run 2 "$OFM" static "$T/in.c3d" -o "$T/s.yml" --settings "$T/s.yml"; has "$T/err" "same file as input $T/s.yml"
run 2 "$OFM" static "$T/in.c3d" -o "$T/sub";     one_line; has "$T/err" "it is a folder"
run 2 "$OFM" static "$T/in.c3d" -o "$T/sub/";    has "$T/err" "it is a folder"
cmp -s "$T/in.c3d" "$T/in.orig" && ok || bad "an input was modified"
[ ! -e "$T/x.calib" ] && ok || bad "a refused run wrote an output"

# unreadable input: exit 3 (i/o) or 4 (format), one line naming the file
run 3 "$OFM" static "$T/missing.c3d" -o "$T/x.calib"; one_line; has "$T/err" "missing.c3d"
run 4 "$OFM" static "$T/in.c3d" -o "$T/x.calib";      one_line; has "$T/err" "in.c3d"
[ ! -e "$T/x.calib" ] && ok || bad "a failed run left an output"

# ---- full runs on the Default subject ----------------------------------------
D=$SHARED/data/openofm/Default
if [ ! -f "$D/static.c3d" ]; then
    echo "cli_model: no shared data ($D): skipped the full runs" >&2
else
    cp "$D/static.c3d" "$T/static.c3d"; cp "$D/dynamic.c3d" "$T/dynamic.c3d"
    chmod u+w "$T"/*.c3d
    "$OFM" static "$T/static.c3d" -o "$T/s.calib" >"$T/out" 2>"$T/err"; rc=$?
    if [ $rc -ne 0 ] && grep -q "not implemented" "$T/err"; then
        echo "cli_model: the model is not implemented yet: skipped the full runs" >&2
    else
        [ $rc -eq 0 ] && ok || { bad "ofm static exit $rc"; cat "$T/err" >&2; }
        cmp -s "$T/static.c3d" "$D/static.c3d" && ok || bad "static.c3d modified"
        [ "$(head -1 "$T/s.calib")" = "# openofm calibration v1" ] && ok || bad "calibration header"
        has "$T/s.calib" "version = 1.0"
        has "$T/s.calib" "point R D1M0 Forefoot = "
        has "$T/s.calib" "point L HFplantar Hindfoot = "
        has "$T/s.calib" "settings.MarkerDiameter = 8"
        # Vicon's plug-in stored RFootLength 214.1892547607422 for this trial
        awk -F' = ' '$1 == "foot_length.R" { d = $2 - 214.1892547607422; if (d < 0) d = -d; exit !(d < 0.01) }' \
            "$T/s.calib" && ok || bad "foot_length.R far from Vicon's 214.189"
        [ ! -e "$T/s.calib.tmp0" ] && ok || bad "temporary file left behind"

        # a calibration with a NaN, infinite or absurd point is refused with
        # its file:line, nothing written (it gave all-NaN angles, exit 0)
        for v in nan inf -1e300 20000; do
            awk -v v="$v" '/^point R D1M0 Forefoot = / && !d { print "point R D1M0 Forefoot = " v " 1 2"; d = 1; next } { print }' \
                "$T/s.calib" >"$T/bad.calib"
            n=$(grep -n '^point R D1M0 Forefoot' "$T/bad.calib" | cut -d: -f1)
            run 4 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/bad.calib" -o "$T/bad.c3d"
            has "$T/err" "bad.calib:$n: point R D1M0 is ($v 1 2)" "calib $v"
            one_line
            [ ! -e "$T/bad.c3d" ] && ok || bad "output written from a $v calibration"
        done

        # flags beat the settings file, which beats PROCESSING (MarkerDiameter 8)
        printf 'subject_params:\n  MarkerDiameter: 12\n  RKneeWidth: 90\n' >"$T/set.yml"
        run 0 "$OFM" static "$T/static.c3d" -o "$T/f.calib" --settings "$T/set.yml" --marker-diameter 14
        has "$T/f.calib" "settings.MarkerDiameter = 14"
        has "$T/f.calib" "settings.RKneeWidth = 90"
        has "$T/f.calib" "settings.LKneeWidth = 91"
        # a flag before --settings still wins
        run 0 "$OFM" static "$T/static.c3d" -o "$T/g.calib" --set MarkerDiameter=15 --settings="$T/set.yml"
        has "$T/g.calib" "settings.MarkerDiameter = 15"
        has "$T/g.calib" "settings.RKneeWidth = 90"
        run 0 "$OFM" static "$T/static.c3d" -o "$T/h.calib" --hindfoot-flat R --set LUseFloorFF=true
        has "$T/h.calib" "settings.RHindFootFlat = 1"
        has "$T/h.calib" "settings.LHindFootFlat = 0"
        has "$T/h.calib" "settings.LUseFloorFF = 1"

        # static with the calibration in the C3D, as Vicon stores it
        run 0 "$OFM" static "$T/static.c3d" -o "$T/s2.calib" --c3d "$T/static_cal.c3d"
        [ -s "$T/static_cal.c3d" ] && ok || bad "--c3d wrote nothing"
        # Vicon's processed static file: calibration in PROCESSING, outputs as points
        run 0 "$OFM" c3d info --json "$T/static_cal.c3d"
        for w in '"%RD1M0X"' '"%LHFplantarZ"' '"RFootLength"' '"OFMVersion"' '"RTIBA"' \
                 '"LArchHeightIndex"' '"RD1M0"' '"TYPE_GROUPS"' '"MODELED_MARKERS"'; do
            has "$T/out" "$w" "static --c3d output"
        done
        cmp -s "$T/s.calib" "$T/s2.calib" && ok || bad "calibration not reproducible"

        # dynamic from the calibration file, from our C3D, and from Vicon's
        run 0 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/s.calib" -o "$T/walk.c3d" --csv "$T/walk.csv"
        cmp -s "$T/dynamic.c3d" "$D/dynamic.c3d" && ok || bad "dynamic.c3d modified"
        [ -s "$T/walk.c3d" ] && ok || bad "no walk.c3d"
        # 205 frames (191-395) + header; every row as wide as the header
        [ "$(wc -l <"$T/walk.csv")" -eq 206 ] && ok || bad "walk.csv: $(wc -l <"$T/walk.csv") lines"
        head -1 "$T/walk.csv" | grep -q '^frame,' && ok || bad "csv header"
        has "$T/walk.csv" "RTIBA_X,RTIBA_Y,RTIBA_Z"
        has "$T/walk.csv" "LHXFFA_X"
        awk -F, 'NR == 1 { n = NF; next } NF != n || $1 != NR + 189 { exit 1 }' "$T/walk.csv" \
            && ok || bad "csv rows: width or frame numbers wrong"
        run 0 "$OFM" c3d info --json "$T/walk.c3d"
        for w in '"RTIBA"' '"LHXFFA"' '"RArchHeightIndex"' '"LHDF0"' '"ANGLES"' '"%RD1M0X"'; do
            has "$T/out" "$w" "dynamic output"
        done
        run 0 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/static_cal.c3d" -o "$T/walk2.c3d"
        # the dynamic output carries the calibration too: the same channels
        run 0 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/walk2.c3d" -o "$T/walk2b.c3d" --csv "$T/walk2b.csv"
        run 0 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/static_cal.c3d" -o "$T/walk2c.c3d" --csv "$T/walk2c.csv"
        cmp -s "$T/walk2b.csv" "$T/walk2c.csv" && ok || bad "calibration from the dynamic output differs"
        run 0 "$OFM" dynamic "$T/dynamic.c3d" --calib "$D/static_processed.c3d" -o "$T/walk3.c3d" --csv "$T/walk3.csv"
        # the version is fixed by the calibration
        run 2 "$OFM" dynamic "$T/dynamic.c3d" --calib "$T/s.calib" -o "$T/w.c3d" --version 1.1
        has "$T/err" "recalibrate"
        # the output of one run is a valid input of the next
        run 0 "$OFM" dynamic "$T/walk.c3d" --calib "$T/s.calib" -o "$T/walk4.c3d" --csv "$T/walk4.csv"
        cmp -s "$T/walk.csv" "$T/walk4.csv" && ok || bad "reprocessing an output changed the channels"

        # process = static + dynamic
        run 0 "$OFM" process --static "$T/static.c3d" --dynamic "$T/dynamic.c3d" -o "$T/p.c3d" \
            --csv "$T/p.csv" --calib-out "$T/p.calib"
        cmp -s "$T/p.calib" "$T/s.calib" && ok || bad "process calibration differs from static's"
        cmp -s "$T/p.csv" "$T/walk.csv" && ok || bad "process CSV differs from dynamic's"
        "$OFM" process --static "$T/static.c3d" --dynamic "$T/dynamic.c3d" -o "$T/p11.c3d" \
            --version 1.1 --calib-out "$T/p11.calib" >"$T/out" 2>"$T/err"; rc=$?
        if [ $rc -ne 0 ] && grep -q "not available yet" "$T/err"; then
            echo "cli_model: v1.1 is not implemented yet: skipped its run" >&2
        else
            [ $rc -eq 0 ] && ok || { bad "process --version 1.1 exit $rc"; cat "$T/err" >&2; }
            has "$T/p11.calib" "version = 1.1"
            has "$T/p11.calib" "settings.Replace4 = 0"
        fi

        # missing markers / subject values: exit 5 with the model's message
        S1=$SHARED/data/c3d/c3d.org/sample_01/Eb015pi.c3d
        if [ -f "$S1" ]; then
            run 5 "$OFM" static "$S1" -o "$T/e.calib"; one_line; has "$T/err" "ofm static: "
            has "$T/err" "RHEE"
        fi
        if command -v perl >/dev/null; then
            # same-length rename of the parameter: MarkerDiameter is gone
            perl -pe 's/MarkerDiameter/MarkerDiametXr/g' "$D/static.c3d" >"$T/nomd_s.c3d"
            perl -pe 's/MarkerDiameter/MarkerDiametXr/g' "$D/dynamic.c3d" >"$T/nomd_d.c3d"
            run 5 "$OFM" process --static "$T/nomd_s.c3d" --dynamic "$T/nomd_d.c3d" -o "$T/e.c3d"
            one_line; has "$T/err" "MarkerDiameter is missing"
            [ ! -e "$T/e.c3d" ] && ok || bad "a failed run wrote its output"
            run 0 "$OFM" process --static "$T/nomd_s.c3d" --dynamic "$T/nomd_d.c3d" -o "$T/e.c3d" --marker-diameter 8
        else
            echo "cli_model: no perl: skipped the missing-subject-value run" >&2
        fi

        # an output whose folder does not exist fails the run before anything
        # is written: no earlier output is left behind
        run 3 "$OFM" process --static "$D/static.c3d" --dynamic "$D/dynamic.c3d" \
            -o "$T/first.c3d" --csv "$T/no/such/dir/x.csv"
        one_line; has "$T/err" "no/such/dir"
        [ ! -e "$T/first.c3d" ] && ok || bad "a failed run left first.c3d"
        run 3 "$OFM" static "$D/static.c3d" -o "$T/first.calib" --c3d "$T/no/such/s.c3d"
        [ ! -e "$T/first.calib" ] && ok || bad "a failed run left first.calib"
    fi
fi

echo "cli_model: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
