#!/usr/bin/env bash
# matlab/tests/run_octave_tests.sh BUILD_DIR — the ctest `octave_mex`: the
# +openofm package in octave-cli with the gateway CMake built into
# BUILD_DIR/matlab/, against mex_reference (the library's numbers) on
# openOFM's Default subject (../shared or $OFM_SHARED). Exit 77 = skipped.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$1
shared=${OFM_SHARED:-$src/../shared}
default=$shared/data/openofm/Default
if ! command -v octave-cli >/dev/null 2>&1; then
  echo "octave_mex skipped: octave-cli not found (apt-get install octave liboctave-dev)"
  exit 77
fi
if [ ! -f "$default/static.c3d" ]; then
  echo "octave_mex skipped: $default not found (set OFM_SHARED or put the shared folder beside the checkout)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ref="$build/matlab/mex_reference"
"$ref" "$default/static.c3d" "$default/dynamic.c3d" "$work/v10"
"$ref" "$default/static.c3d" "$default/dynamic.c3d" "$work/v11" version=1.1
"$ref" "$default/static.c3d" "$default/dynamic.c3d" "$work/options" RHindFootFlat=1 \
  LHindFootFlat=0 MarkerDiameter=14 Replace4=0 RKneeWidth=100
# events as `ofm events --json` gives them (when the build has the command)
if "$build/ofm" events --help >/dev/null 2>&1; then
  "$build/ofm" events "$default/dynamic.c3d" --json >"$work/events.json"
  # and with a settings file whose markers: map hides the left heel and toe
  printf 'markers:\n  XHEE: LHEE\n  XTOE: LTOE\n' >"$work/map.yml"
  # a walk whose LASI and RTHI carry other names, and the map back
  printf 'markers:\n  Hueft_L: LASI\n  Oberschenkel_R: RTHI\n' >"$work/rev.yml"
  printf 'markers:\n  LASI: Hueft_L\n  RTHI: Oberschenkel_R\n' >"$work/fwd.yml"
  "$build/ofm" events "$default/dynamic.c3d" -o "$work/walk_renamed.c3d" \
    --settings "$work/rev.yml" >/dev/null 2>&1
  "$build/ofm" events "$default/dynamic.c3d" --json --settings "$work/map.yml" \
    >"$work/events_map.json" 2>/dev/null
fi
# gait cycles as `ofm cycles` gives them (CSV %.9g, JSON), on the processed
# trial with its events (when the build has the commands)
if "$build/ofm" cycles --help >/dev/null 2>&1 && "$build/ofm" events --help >/dev/null 2>&1; then
  "$build/ofm" process --static "$default/static.c3d" --dynamic "$default/dynamic.c3d" \
    -o "$work/processed.c3d" >/dev/null
  "$build/ofm" events "$work/processed.c3d" -o "$work/with_events.c3d" >/dev/null
  "$build/ofm" cycles "$work/with_events.c3d" -o "$work/cycles.csv" --json >"$work/cycles.json"
  "$ref" --nan-event "$work/with_events.c3d" "$work/nan_event.c3d"
fi
# Plug-in Gait kinetics as `ofm static` + `ofm dynamic --kinetics on` give
# them (CSV, 9 digits) on a Vicon walk with two force plates, its own
# first frames as the static (when the build has the command and the data)
kin=$shared/data/events/biomechZoo_HC002D06.c3d
if [ -f "$kin" ] && "$build/ofm" dynamic --help 2>/dev/null | grep -q -- --kinetics; then
  "$build/ofm" static "$kin" --pig only -o "$work/kin.calib" >/dev/null
  "$build/ofm" dynamic "$kin" --calib "$work/kin.calib" --pig only --kinetics on \
    -o "$work/kin.c3d" --csv "$work/kin.csv" >/dev/null 2>&1
  cp "$kin" "$work/kin_trial.c3d"
fi
# addpath of matlab/ and build/matlab/ is all a user needs; run from elsewhere
cd "$work"
octave-cli --no-gui --norc --quiet --eval "
  addpath('$src/matlab'); addpath('$build/matlab'); addpath('$here');
  try
    test_openofm_mex('$default', '$work', '$work');
  catch e
    fprintf(2, '%s\n', e.message);
    exit(1);
  end" 2>&1 | grep -v "ignoring const execution_exception"
