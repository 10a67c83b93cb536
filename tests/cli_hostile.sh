#!/usr/bin/env bash
# tests/cli_hostile.sh — `ofm process` on truncated and bit-flipped copies of
# the Default trials, on its own input as output, and interrupted.
#
# Every run must end with status 0 or one of the documented codes 2..6
# (never a signal: status >= 128); a failing run prints exactly one line on
# stderr ("ofm process: ...") and leaves no output file (nor a temporary
# one) behind; a successful run leaves a complete, readable output; the
# input files are never changed (checksums before/after). An interrupted
# run (SIGINT) leaves nothing partial under the final name. A gapped trial
# made by bench_memory shows the gap rules and --gap-fill end to end.
# Skipped (77) without the CLI or ../shared.
set -u
ofm=${OFM_CLI:-}
src=${OFM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
shared=${OFM_SHARED:-$src/../shared}
def=$shared/data/openofm/Default
if [ -z "$ofm" ] || [ ! -x "$ofm" ] || [ ! -r "$def/dynamic.c3d" ]; then
    echo "skipped: needs OFM_CLI and the shared data, not found under $shared (set OFM_SHARED to the shared folder, or put it beside the checkout as ../shared)"
    exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
checks=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

cp "$def/static.c3d" "$def/dynamic.c3d" "$work/"
chmod u+w "$work"/*.c3d
cd "$work" || exit 1
sums_before=$(sha256sum static.c3d dynamic.c3d)

# run_case NAME STATIC DYNAMIC: one `ofm process`, output out_NAME.c3d
run_case() {
    local name=$1 st=$2 dy=$3 out=out_$1.c3d
    "$ofm" process --static "$st" --dynamic "$dy" -o "$out" \
        >"$name.stdout" 2>"$name.stderr"
    local rc=$?
    checks=$((checks + 1))
    if [ $rc -ge 128 ]; then
        fail "$name: killed by signal $((rc - 128))"
    elif [ $rc -eq 0 ]; then
        # a success must leave a complete, readable output
        if ! "$ofm" c3d info "$out" >/dev/null 2>&1; then
            fail "$name: exit 0 but $out is missing or unreadable"
        fi
    elif [ $rc -lt 2 ] || [ $rc -gt 6 ]; then
        fail "$name: exit status $rc is not a documented code (2..6): $(head -c 300 "$name.stderr")"
    else
        # one error line; reader warnings ("ofm process: warning: ...")
        # may precede it
        local lines
        lines=$(grep -v -c '^ofm process: warning: ' "$name.stderr")
        if [ "$lines" -ne 1 ]; then
            fail "$name: exit $rc with $lines error lines on stderr (want 1): $(head -c 300 "$name.stderr")"
        elif ! grep -v '^ofm process: warning: ' "$name.stderr" | grep -q '^ofm process: '; then
            fail "$name: message not 'ofm process: ...': $(cat "$name.stderr")"
        fi
        if [ -e "$out" ]; then
            fail "$name: exit $rc but $out was written"
        fi
    fi
    # nothing else may appear: no temporary files left behind
    local extra
    extra=$(ls -A | grep -v -E '^(static|dynamic)\.c3d$|\.std(out|err)$|^out_.*\.c3d$|^(t|f)_' || true)
    if [ -n "$extra" ]; then
        fail "$name: left behind: $extra"
        rm -f $extra
    fi
    rm -f "$out"
    last_rc=$rc
}

# 0. the untouched files work
run_case good static.c3d dynamic.c3d
[ "$last_rc" -eq 0 ] || fail "Default files do not process (exit $last_rc): $(cat good.stderr)"

# 1. truncations of either file at many lengths
for f in dynamic static; do
    size=$(stat -c %s $f.c3d)
    for len in 0 1 100 511 512 513 1024 1500 2048 4096 8192 $((size / 2)) $((size - 513)) $((size - 1))  ; do
        [ "$len" -lt "$size" ] || continue
        head -c "$len" $f.c3d >"t_${f}_$len.c3d"
        if [ $f = dynamic ]; then
            run_case "trunc_${f}_$len" static.c3d "t_${f}_$len.c3d"
        else
            run_case "trunc_${f}_$len" "t_${f}_$len.c3d" dynamic.c3d
        fi
        rm -f "t_${f}_$len.c3d"
    done
done

# 2. bit flips: a fixed sequence (reproducible), 1 to 8 random bits per
#    copy, weighted to the header and parameter blocks where bytes matter
RANDOM=4242
flip_copy() { # flip_copy IN OUT NBITS LIMIT
    cp "$1" "$2"
    local i off byte bit
    for ((i = 0; i < $3; i++)); do
        off=$(((RANDOM * 32768 + RANDOM) % $4))
        byte=$(od -An -tu1 -j "$off" -N1 "$2" | tr -d ' ')
        bit=$((1 << (RANDOM % 8)))
        printf "$(printf '\\%03o' $((byte ^ bit)))" |
            dd of="$2" bs=1 seek="$off" conv=notrunc status=none
    done
}
for k in $(seq 1 25); do
    for f in dynamic static; do
        size=$(stat -c %s $f.c3d)
        limit=$size
        [ $((k % 2)) -eq 0 ] && limit=$((size < 12288 ? size : 12288))
        flip_copy $f.c3d "f_$f$k.c3d" $((1 + k % 8)) "$limit"
        if [ $f = dynamic ]; then
            run_case "flip_${f}_$k" static.c3d "f_$f$k.c3d"
        else
            run_case "flip_${f}_$k" "f_$f$k.c3d" dynamic.c3d
        fi
        rm -f "f_$f$k.c3d"
    done
done

# 3. the output may not be an input, however it is spelled
for target in dynamic.c3d static.c3d ./dynamic.c3d ../"$(basename "$work")"/static.c3d; do
    "$ofm" process --static static.c3d --dynamic dynamic.c3d -o "$target" \
        >/dev/null 2>refuse.stderr
    rc=$?
    checks=$((checks + 1))
    [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "-o $target over an input: exit $rc"
    [ "$(wc -l <refuse.stderr)" -eq 1 ] || fail "-o $target: not one line: $(cat refuse.stderr)"
done
ln -s dynamic.c3d link.c3d
ln dynamic.c3d hard.c3d
for target in link.c3d hard.c3d; do
    "$ofm" process --static static.c3d --dynamic dynamic.c3d -o "$target" \
        >/dev/null 2>refuse.stderr
    rc=$?
    checks=$((checks + 1))
    [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "-o $target (a link to an input): exit $rc"
done
rm -f link.c3d hard.c3d refuse.stderr

# 4. an interrupted run leaves nothing partial under the final name: a long
#    trial (bench_memory --make, 50,000 frames: about 0.3 s here) interrupted
#    at several moments. `ofm process` holds the signals while it processes
#    and writes, so a run that gets one either ends by it before writing or
#    writes the whole file and then ends by it
maker=${OFM_BUILD_DIR:-$src/build}/bench/bench_memory
if [ -x "$maker" ]; then
    OFM_SHARED=$shared "$maker" --make 50000 long.c3d >/dev/null 2>&1 ||
        fail "bench_memory --make failed"
    t_ref=$(date +%s%N)
    "$ofm" process --static static.c3d --dynamic long.c3d -o ref_long.c3d \
        >/dev/null 2>&1 || fail "the long trial does not process"
    ref_ms=$(( ($(date +%s%N) - t_ref) / 1000000 ))
    ref_size=$(stat -c %s ref_long.c3d 2>/dev/null || echo 0)
    # a non-interactive shell starts background jobs with SIGINT ignored:
    # env --default-signal gives the program the default action back
    defsig=
    env --default-signal=INT true 2>/dev/null && defsig="env --default-signal=INT"
    interrupted=0
    # Windows has no signals: there ^C typed on the console (script(1) gives
    # one; Wine's console makes it CTRL_C_EVENT) at the same moments, after
    # Wine's start-up; interrupted = STATUS_CONTROL_C_EXIT, whose low byte is 58
    # (script runs the command with $SHELL: bash, which waits for the program
    # on ^C and prints its status; dash, the default /bin/sh, dies at once)
    # the moments are fractions of the reference run's own work (so a
    # faster program or machine still gets its runs cut short): 3 %, 15 %,
    # 30 %, 60 %, 8 %, 45 % of it (under Wine: after Wine's start-up)
    startup=0
    if [ "${OFM_TARGET:-}" = windows ]; then
        t0=$(date +%s%N); "$ofm" --version >/dev/null; startup=$(( ($(date +%s%N) - t0) / 1000000 ))
    fi
    work_ms=$(( ref_ms - startup > 50 ? ref_ms - startup : 50 ))
    at() { awk "BEGIN { printf \"%.3f\", $work_ms * $1 / 1000 }"; }
    runs="INT:$(at 0.03) INT:$(at 0.15) INT:$(at 0.30) INT:$(at 0.60) TERM:$(at 0.08) TERM:$(at 0.45)"
    if [ "${OFM_TARGET:-}" = windows ]; then
        echo "skipped on Windows: SIGINT/SIGTERM by kill (no signals there; Ctrl-C on the console at the same moments)"
        runs="C:$(at 0.03) C:$(at 0.15) C:$(at 0.30) C:$(at 0.60) C:$(at 0.08) C:$(at 0.45)"
        command -v script >/dev/null 2>&1 || { runs=""; echo "skipped: Ctrl-C on the console (needs script(1))"; }
    fi
    for run in $runs; do
        sig=${run%%:*} delay=${run#*:}
        [ "$sig" = INT ] && [ -z "$defsig" ] && sig=TERM
        if [ "$sig" = C ]; then
            rm -f cc.txt
            ( sleep "$(awk "BEGIN { print $delay + $startup / 1000 }")"; printf '\003'
              for i in $(seq 1 1000); do grep -q 'exit=' cc.txt 2>/dev/null && break; sleep 0.01; done
            ) | SHELL=$BASH timeout 60 script -qec "'$ofm' process --static static.c3d --dynamic long.c3d -o int_long.c3d >/dev/null 2>&1; echo exit=\$?" /dev/null > cc.txt
            rc=$(tr -d '\r' < cc.txt | sed 's/\x1b\[[?0-9;]*[a-zA-Z]//g' | sed -n 's/.*exit=\([0-9]*\).*/\1/p')
            [ "$rc" = 58 ] && interrupted=$((interrupted + 1))
            rc=${rc:-none}
        else
            $defsig "$ofm" process --static static.c3d --dynamic long.c3d \
                -o int_long.c3d >/dev/null 2>&1 &
            pid=$!
            sleep "$delay"
            kill -"$sig" "$pid" 2>/dev/null
            wait "$pid"
            rc=$?
            [ $rc -ge 128 ] && interrupted=$((interrupted + 1))
        fi
        checks=$((checks + 1))
        if [ -e int_long.c3d ]; then
            # finished before the signal: then it must be the whole file
            size=$(stat -c %s int_long.c3d)
            [ "$size" -eq "$ref_size" ] && cmp -s int_long.c3d ref_long.c3d ||
                fail "interrupted after ${delay}s (exit $rc): SIG$sig: partial int_long.c3d ($size of $ref_size bytes)"
        fi
        left=$(ls -A | grep -E '^int_long\.c3d.+' || true)
        checks=$((checks + 1))
        if [ -n "$left" ]; then
            fail "SIG$sig after ${delay}s (exit $rc) left a temporary file: $left"
            rm -f $left
        fi
        rm -f int_long.c3d
    done
    # the runs must really have been cut short, or this proves nothing
    checks=$((checks + 1))
    [ $interrupted -ge 3 ] || fail "only $interrupted of 6 runs were interrupted"
    echo "interrupted $interrupted of 6 runs (at $runs; the run's work took $work_ms ms), nothing partial left"
    rm -f long.c3d ref_long.c3d
else
    echo "note: $maker not built (OFM_BENCH=OFF): interrupt test not run"
fi

# 5a. a 20-frame gap in RP1M through the command line: v1.0 fills it
#     (REPLACE4), v1.1 leaves RFFHFA empty in exactly those 20 rows, and
#     --gap-fill fills it in both versions (the option reaches the model)
empty_rows() { # empty_rows CSV COLUMN: rows (0-based) with an empty cell
    awk -F, -v col="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; next }
        c && $c == "" { printf "%d ", NR - 2 }' "$1"
}
if [ -x "$maker" ]; then
    OFM_SHARED=$shared "$maker" --make 205 gap.c3d RP1M 110 130 >/dev/null 2>&1 ||
        fail "bench_memory --make with a gap failed"
    for run in "1.0:" "1.1:" "1.0:--gap-fill" "1.1:--gap-fill" \
               "1.0:--gap-fill=rigid" "1.1:--gap-fill=auto"; do
        v=${run%%:*} opt=${run#*:}
        "$ofm" process --static static.c3d --dynamic gap.c3d -o out_gap.c3d \
            --csv gap.csv --version "$v" $opt >/dev/null 2>gap.stderr
        rc=$?
        checks=$((checks + 1))
        if [ $rc -ne 0 ]; then
            fail "gap, v$v $opt: exit $rc: $(cat gap.stderr)"
            continue
        fi
        got=$(empty_rows gap.csv RFFHFA_X)
        want=
        [ "$v" = 1.1 ] && [ -z "$opt" ] && want=$(seq -s ' ' 110 129)' '
        [ "$got" = "$want" ] || fail "gap, v$v $opt: RFFHFA empty in rows '$got', want '$want'"
        [ -z "$(empty_rows gap.csv LFFHFA_X)" ] || fail "gap, v$v $opt: LFFHFA empty somewhere"
        rm -f out_gap.c3d gap.csv gap.stderr
    done
    # --json: the record says what the fill did (docs/outputs.md)
    "$ofm" process --static static.c3d --dynamic gap.c3d -o out_gap.c3d \
        --version 1.1 --gap-fill --json >gap.json 2>gap.stderr
    checks=$((checks + 1))
    grep -q '"name": "RP1M", "kind": "GAPFILL", "frames": 20' gap.json ||
        fail "--json: no GAPFILL entry of 20 frames for RP1M: $(head -c 300 gap.json)"
    "$ofm" process --static static.c3d --dynamic gap.c3d -o out_gap.c3d \
        --gap-fill=sometimes >/dev/null 2>gap.stderr
    rc=$?
    checks=$((checks + 1))
    [ $rc -eq 2 ] && grep -q "not auto, rigid or none" gap.stderr ||
        fail "--gap-fill=sometimes: exit $rc: $(cat gap.stderr)"
    rm -f out_gap.c3d gap.json gap.stderr gap.c3d
fi

# 5b. a subject value missing from both C3D files (its parameter renamed in
#    place, same length): exit 5, one line naming the value, a file and how
#    to supply it
for value in MarkerDiameter LLegLength RKneeWidth; do
    bad=$(printf '%s' "$value" | sed 's/.$/q/')
    for f in static dynamic; do
        perl -0777 -pe "s/$value/$bad/g" <$f.c3d >"t_$f.c3d"
    done
    "$ofm" process --static t_static.c3d --dynamic t_dynamic.c3d -o out_sv.c3d \
        >/dev/null 2>sv.stderr
    rc=$?
    checks=$((checks + 1))
    msg=$(grep -v '^ofm process: warning: ' sv.stderr)
    [ $rc -eq 5 ] || fail "$value missing: exit $rc (want 5): $msg"
    [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "$value missing: not one line: $msg"
    case $msg in
    *"$value"*t_*.c3d*|*t_*.c3d*"$value"*) ;;
    *) fail "$value missing: message does not name the value and a file: $msg" ;;
    esac
    case $msg in
    *--set*|*settings*) ;;
    *) fail "$value missing: message does not say how to supply it: $msg" ;;
    esac
    [ ! -e out_sv.c3d ] || fail "$value missing: output written"
    rm -f t_static.c3d t_dynamic.c3d out_sv.c3d sv.stderr
done

# impossible values on the command line are refused the same way
# (Plug-in Gait's and the kinetics' values too: they ran with exit 0)
for kv in MarkerDiameter=0 MarkerDiameter=-8 RLegLength=0 Bodymass=-70 Bodymass=1e-300 \
          LSoleDelta=1e9 PiGMarkerDiameter=-14 RAsisTrocanterDistance=1e9 LAnkleAbAdd=400; do
    "$ofm" process --static static.c3d --dynamic dynamic.c3d -o out_sv.c3d \
        --set "$kv" >/dev/null 2>sv.stderr
    rc=$?
    checks=$((checks + 1))
    [ $rc -eq 5 ] || fail "--set $kv: exit $rc (want 5): $(cat sv.stderr)"
    grep -q "${kv%%=*}" sv.stderr || fail "--set $kv: value not named: $(cat sv.stderr)"
    [ ! -e out_sv.c3d ] || fail "--set $kv: output written"
    rm -f out_sv.c3d sv.stderr
done

# an InterAsisDistance of 0 is "measured", as docs/settings.md says (it was
# refused as not a length)
"$ofm" process --static static.c3d --dynamic dynamic.c3d -o out_sv.c3d \
    --set InterAsisDistance=0 >/dev/null 2>sv.stderr
rc=$?
checks=$((checks + 1))
[ $rc -eq 0 ] && [ -s out_sv.c3d ] || fail "--set InterAsisDistance=0: exit $rc: $(cat sv.stderr)"
rm -f out_sv.c3d sv.stderr

# 6. the inputs are as they were
sums_after=$(sha256sum static.c3d dynamic.c3d)
checks=$((checks + 1))
[ "$sums_before" = "$sums_after" ] || fail "an input file changed"

echo "cli_hostile: $checks runs/checks, $fails failed"
[ $fails -eq 0 ]
