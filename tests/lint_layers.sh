#!/bin/bash
# lint_layers.sh — one direction of dependency between the library's
# folders, checked from the #include lines. The layers, lowest first:
#
#   platform  util  geom  c3d  forceplate  subject  model  synth  pig  process
#   gait  report  cli
#
# A file may include headers of its own folder and of folders below it,
# never of one above. A public header (include/ofm/NAME.h) belongs to the
# layer that implements it (the table below), so the same rule holds for
# them. matlab/, python/, tests/, fuzz/ and bench/ stand above everything.
set -u
cd "${OFM_SOURCE_DIR:-$(dirname "$0")/..}" || exit 1
layers="platform util geom c3d forceplate subject model synth pig process gait report cli"
rank() {
    local i=0 l
    for l in $layers; do
        [ "$l" = "$1" ] && { echo $i; return; }
        i=$((i + 1))
    done
    echo -1
}
# include/ofm/NAME.h -> the layer that implements it
public_layer() {
    case "$1" in
        error) echo util ;;
        c3d) echo c3d ;;
        forceplate) echo forceplate ;;
        settings) echo subject ;;
        model|quality|compare|archive) echo model ;;
        synth) echo synth ;;
        pig|kinetics) echo pig ;;
        process|capi|validate|sessions) echo process ;;
        gait|cycles|bands) echo gait ;;
        report) echo report ;;
        *) echo unknown ;;
    esac
}
fail=0
for f in $(find src -name '*.[ch]' | sort); do
    dir=${f#src/}; dir=${dir%%/*}
    me=$(rank "$dir")
    if [ "$me" -lt 0 ]; then echo "$f: folder src/$dir/ is not in the layer list of tests/lint_layers.sh"; fail=1; continue; fi
    while IFS= read -r inc; do
        case "$inc" in
            ofm/*) name=${inc#ofm/}; name=${name%.h}; to=$(public_layer "$name") ;;
            */*) to=${inc%%/*} ;;
            *) continue ;;
        esac
        r=$(rank "$to")
        if [ "$r" -lt 0 ]; then echo "$f: includes \"$inc\" of no known layer"; fail=1
        elif [ "$r" -gt "$me" ]; then echo "$f: includes \"$inc\" ($to) from below ($dir)"; fail=1; fi
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f")
done
for h in include/ofm/*.h; do
    name=$(basename "$h" .h)
    me=$(rank "$(public_layer "$name")")
    if [ "$me" -lt 0 ]; then echo "$h: no layer (add it to public_layer in tests/lint_layers.sh)"; fail=1; continue; fi
    while IFS= read -r inc; do
        case "$inc" in ofm/*) ;; *) echo "$h: includes private \"$inc\""; fail=1; continue ;; esac
        n=${inc#ofm/}; n=${n%.h}
        r=$(rank "$(public_layer "$n")")
        [ "$r" -gt "$me" ] && { echo "$h: includes \"$inc\" from below"; fail=1; }
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$h")
done
[ $fail -eq 0 ] && echo "layers: every include points down ($layers)"
exit $fail
