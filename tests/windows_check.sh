#!/usr/bin/env bash
# tests/windows_check.sh — the Windows x86-64 path, cross-built with
# MinGW-w64 and run under Wine (check.sh's "windows build and tests" stage):
#   1. cross-build build-win/: ofm.dll + libofm.dll.a, libofm.a, ofm.exe,
#      the benchmarks and the tests (cmake/mingw-w64.cmake); every
#      benchmark is run briefly under Wine (it works; Wine's times are
#      not Windows' times);
#   2. every C test program (all of tests/test_*.c) under Wine (ctest:
#      CMAKE_CROSSCOMPILING_EMULATOR);
#   3. byte identity with the Linux build (build/ofm, made by check.sh
#      stage 1): Default v1.0 and v1.1 (C3D and CSV) and the demo session;
#   4. every CLI shell test (tests/cli_*.sh) driving ofm.exe through Wine
#      (OFM_CLI = a wrapper, OFM_TARGET=windows). A check that is POSIX by
#      nature prints "skipped on Windows: <reason>" and the rest runs:
#      kill -INT/-TERM (no signals on Windows: Ctrl-C typed on the console
#      instead, cli_outsafe and cli_hostile), ulimit -f, Latin-1 and '"'/tab
#      file names (UTF-16 names), a dangling Unix symlink and a Unix socket
#      (Wine does not list / cannot examine them), the progress bar on a
#      terminal (Wine's console repaints it), the PNG of rsvg-convert (none
#      for Windows here; Wine starts the Linux one without a process handle).
# Skipped, with a message, when x86_64-w64-mingw32-gcc or Wine is absent.
# The Wine prefix is a temporary folder, removed at the end.
# Wine: wine64 on PATH, else Debian's ${OFM_WINE_DIR:-/usr/lib/wine}/wine64.
# Under tests/check.sh the outcome goes to its summary ($OFM_CHECK_SUMMARY).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=${OFM_JOBS:-$(nproc 2>/dev/null || echo 2)}
note() { [ -z "${OFM_CHECK_SUMMARY:-}" ] || echo "$1|$2" >> "$OFM_CHECK_SUMMARY"; }

if ! command -v x86_64-w64-mingw32-gcc >/dev/null 2>&1; then
  echo "windows stage skipped: no x86_64-w64-mingw32-gcc (Debian: gcc-mingw-w64-x86-64)"
  note skipped "windows stage (no x86_64-w64-mingw32-gcc)"
  exit 0
fi
wine=""
if command -v wine64 >/dev/null 2>&1; then wine=$(command -v wine64)
elif [ -x "${OFM_WINE_DIR:-/usr/lib/wine}/wine64" ]; then wine=${OFM_WINE_DIR:-/usr/lib/wine}/wine64
fi
if [ -z "$wine" ]; then
  echo "windows stage skipped: no wine64 (Debian: wine64)"
  note skipped "windows stage (no wine64)"
  exit 0
fi
[ -x build/ofm ] || { echo "windows stage: build/ofm missing (run check.sh stage 1 first)"; exit 1; }

export OFM_WINE=$wine
export OFM_WINEPREFIX
OFM_WINEPREFIX=$(mktemp -d "${TMPDIR:-/tmp}/openofm-wine.XXXXXX")
work=$(mktemp -d)
cleanup() {
  WINEPREFIX=$OFM_WINEPREFIX "$(dirname "$wine")/wineserver" -k 2>/dev/null || true
  rm -rf "$OFM_WINEPREFIX" "$work"
}
trap cleanup EXIT
t0=$(date +%s)

echo "-- cross-build (MinGW-w64, $wine)"
cmake --toolchain cmake/mingw-w64.cmake -S . -B build-win -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build-win -j"$jobs" >/dev/null
ls build-win/ofm.exe build-win/ofm.dll build-win/libofm.dll.a build-win/libofm.a >/dev/null
echo "built: ofm.exe ofm.dll libofm.dll.a libofm.a, $(ls build-win/bench/*.exe | wc -l) benchmarks, $(ls build-win/tests/*.exe | wc -l) test programs ($(( $(date +%s) - t0 )) s)"

run() { "$root/cmake/wine-run.sh" "$root/build-win/ofm.exe" "$@"; }
t1=$(date +%s)
# (no persistent wineserver, -p: the Wine services it keeps up would hold
# the first test's output pipe open, and ctest would wait for ever)
run --version >/dev/null # creates the Wine prefix once, before parallel tests
echo "wine prefix ready ($(( $(date +%s) - t1 )) s)"

echo "-- C tests under Wine"
t1=$(date +%s)
# every tests/test_*.c program (all that ctest runs on Linux) is built here
nsrc=$(ls tests/test_*.c | wc -l)
nwin=$(ctest --test-dir build-win -N -R '^test_' | sed -n 's/^Total Tests: //p')
if [ "$nwin" -ne "$nsrc" ]; then
  echo "windows stage: $nwin of the $nsrc C test programs are built for Windows"; exit 1
fi
ctest --test-dir build-win --output-on-failure -j"$jobs" -R '^test_' | tee "$work/ctest.log"
nskip=$(grep -c '\*\*\*Skipped' "$work/ctest.log" || true)
if [ "$nskip" -eq 0 ]; then
  echo "all $nwin C test programs passed under Wine ($(( $(date +%s) - t1 )) s)"
else
  echo "$(( nwin - nskip )) of the $nwin C test programs passed under Wine, $nskip skipped ($(( $(date +%s) - t1 )) s)"
fi

echo "-- benchmarks under Wine (each runs briefly and exits 0; Wine's times are not Windows')"
t1=$(date +%s)
nbench=$(ls bench/bench_*.c | wc -l)
nbwin=$(ls build-win/bench/bench_*.exe | wc -l)
if [ "$nbwin" -ne "$nbench" ]; then
  echo "windows stage: $nbwin of the $nbench benchmarks are built for Windows"; exit 1
fi
bshared=${OFM_SHARED:-$root/../shared}
bench_smoke() { # name args...
  local name=$1; shift
  if OFM_SHARED=$bshared "$root/cmake/wine-run.sh" "$root/build-win/bench/$name.exe" "$@" \
       > "$work/$name.log" 2>&1; then
    echo "ran $name under Wine: $(tail -1 "$work/$name.log")"
  else
    echo "FAILED $name under Wine:"; tail -5 "$work/$name.log"; exit 1
  fi
}
if [ -f "$bshared/data/openofm/Default/static.c3d" ]; then
  bench_smoke bench_wholeprocess "$root/build-win/ofm.exe" 2
  bench_smoke bench_process "$bshared/data/openofm/Default/static.c3d" \
    "$bshared/data/openofm/Default/dynamic.c3d" 3
  bench_smoke bench_c3d_read "$bshared/data/openofm/Default/dynamic.c3d" 3
  bench_smoke bench_long 500
  bench_smoke bench_memory 500
  bench_smoke bench_batch "$root/build-win/ofm.exe" 10 2 2
  bench_smoke bench_norms 4
  echo "all $nbench benchmarks ran under Wine ($(( $(date +%s) - t1 )) s)"
else
  echo "benchmarks under Wine skipped: they need the shared data ($bshared; set OFM_SHARED)"
fi

echo "-- byte identity, Linux build/ofm vs Windows ofm.exe under Wine"
t1=$(date +%s)
shared=${OFM_SHARED:-$root/../shared}
def=$shared/data/openofm/Default
ident=0
compare() { # label linux-file windows-file
  if cmp -s "$2" "$3"; then
    echo "identical $1 sha256 $(sha256sum < "$2" | cut -c1-16)"
  else
    echo "DIFFERENT $1: $(cmp "$2" "$3" | head -1)"; ident=1
  fi
}
if [ -f "$def/static.c3d" ]; then
  for v in 1.0 1.1; do
    build/ofm process --static "$def/static.c3d" --dynamic "$def/dynamic.c3d" --model $v \
      -o "$work/lin$v.c3d" --csv "$work/lin$v.csv" 2>/dev/null
    run process --static "$def/static.c3d" --dynamic "$def/dynamic.c3d" --model $v \
      -o "$work/win$v.c3d" --csv "$work/win$v.csv" 2>/dev/null
    compare "Default v$v C3D" "$work/lin$v.c3d" "$work/win$v.c3d"
    compare "Default v$v CSV" "$work/lin$v.csv" "$work/win$v.csv"
  done
  build/ofm c3d export "$def/dynamic.c3d" -o "$work/lin-markers.csv"
  run c3d export "$def/dynamic.c3d" -o - > "$work/win-markers.csv"
  compare "Default markers CSV (stdout)" "$work/lin-markers.csv" "$work/win-markers.csv"
else
  echo "shared data not found ($shared): Default comparison skipped (set OFM_SHARED)"
fi
build/ofm demo "$work/demo-lin" >/dev/null
run demo "$work/demo-win" >/dev/null
for f in "$work"/demo-lin/*; do
  compare "demo $(basename "$f")" "$f" "$work/demo-win/$(basename "$f")"
done
echo "byte identity: $(( $(date +%s) - t1 )) s"
[ $ident -eq 0 ] || { echo "windows stage: outputs differ"; exit 1; }

echo "-- CLI shell tests through Wine (OFM_CLI = ofm.exe under Wine)"
t1=$(date +%s)
cat > "$work/ofm-wine" <<EOF
#!/bin/sh
exec "$root/cmake/wine-run.sh" "$root/build-win/ofm.exe" "\$@"
EOF
chmod +x "$work/ofm-wine"
fails=0
all=$(cd tests && ls cli_*.sh | sed 's/\.sh$//')
for t in ${OFM_WINE_CLI_TESTS:-$all}; do
  s=$(date +%s)
  # OFM_BUILD_DIR: the Linux build's helpers (test_c3d_limits --write,
  # bench_memory --make) make input files
  if OFM_TARGET=windows OFM_CLI=$work/ofm-wine OFM_SOURCE_DIR=$root OFM_BUILD_DIR=$root/build \
     OFM_SHARED=$shared bash "tests/$t.sh" > "$work/$t.log" 2>&1; then
    nskip=$(grep -c '^skipped on Windows' "$work/$t.log" || true)
    echo "passed $t under Wine ($(( $(date +%s) - s )) s$([ "$nskip" -gt 0 ] && echo ", $nskip check(s) skipped on Windows"))"
    grep '^skipped on Windows' "$work/$t.log" | sed 's/^/    /' || true
  else
    rc=$?
    if [ $rc -eq 77 ]; then echo "skipped $t"; else echo "FAILED $t under Wine:"; tail -20 "$work/$t.log"; fails=1; fi
  fi
done
echo "CLI tests under Wine: $(echo $all | wc -w) scripts, $(( $(date +%s) - t1 )) s"
[ $fails -eq 0 ] || exit 1
echo "windows stage passed in $(( $(date +%s) - t0 )) s"
note ran "windows stage (MinGW-w64 build, C and CLI tests under Wine, byte identity)"
