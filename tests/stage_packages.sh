#!/usr/bin/env bash
# tests/stage_packages.sh — the release archives as a user gets them
# (tests/check.sh runs it after the release build):
#   Linux:   cpack in build/ -> openofm-VERSION-Linux-x86_64.tar.gz, unpacked
#            into an empty folder: the files are there, bin/ofm is statically
#            linked (file, ldd), `ofm demo` runs from an empty folder, and a C
#            program builds against the unpacked headers and library through
#            its openofm.pc;
#   Windows: the MinGW-w64 cross build of the library and ofm.exe
#            (build-win-pkg/: cmake --toolchain cmake/mingw-w64.cmake
#            -DOFM_TESTS=OFF -DOFM_BENCH=OFF) -> cpack ->
#            openofm-VERSION-win64.zip, unpacked into an empty folder, and
#            `ofm.exe demo` run there under Wine (WINEPREFIX a temporary
#            folder, WINEDEBUG=-all); its ofm-demo/ files must equal the
#            Linux package's byte for byte. Skipped with a message without
#            MinGW-w64, Wine or cmake/mingw-w64.cmake.
# Under tests/check.sh the outcome goes to its summary ($OFM_CHECK_SUMMARY).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "packages: FAILED: $*"; exit 1; }
note() { [ -z "${OFM_CHECK_SUMMARY:-}" ] || echo "$1|$2" >> "$OFM_CHECK_SUMMARY"; }

# ---- Linux ------------------------------------------------------------------
start=$(date +%s)
[ -f build/CPackConfig.cmake ] || fail "build/ is not configured (run the release build first)"
(cd build && cpack -G TGZ -B "$work/pkg" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack (Linux)"; }
tgz=$(ls "$work"/pkg/openofm-*-Linux-x86_64.tar.gz 2>/dev/null) || fail "no openofm-*-Linux-x86_64.tar.gz made"
mkdir "$work/linux" "$work/linux-run"
tar xzf "$tgz" -C "$work/linux"
top=$(ls -d "$work"/linux/openofm-*-Linux-x86_64)
for f in bin/ofm lib/libofm.a lib/libofm.so include/ofm/model.h include/ofm/capi.h \
         lib/pkgconfig/openofm.pc share/man/man1/ofm.1 share/doc/openofm/README.md \
         share/doc/openofm/LICENSE; do
  [ -e "$top/$f" ] || fail "$(basename "$tgz") lacks $f"
done
if command -v file >/dev/null 2>&1; then
  file "$top/bin/ofm" | grep -q "statically linked" || fail "bin/ofm is not statically linked: $(file "$top/bin/ofm")"
else
  echo "packages: the static-link check by file(1) skipped (no file: Debian file)"
  note skipped "packages: file(1) check (no file)"
fi
if ldd "$top/bin/ofm" >"$work/ldd.log" 2>&1; then
  cat "$work/ldd.log"; fail "bin/ofm has dynamic dependencies"
fi
(cd "$work/linux-run" && "$top/bin/ofm" demo >"$work/demo.log" 2>&1) || { cat "$work/demo.log"; fail "ofm demo (Linux package)"; }
[ -f "$work/linux-run/ofm-demo/dynamic-v1.0.c3d" ] || fail "ofm demo wrote no ofm-demo/dynamic-v1.0.c3d"
echo "packages: $(basename "$tgz"): $(file -b "$top/bin/ofm" 2>/dev/null | cut -d, -f1-4); ldd: $(head -n 1 "$work/ldd.log" | tr -d '\t'); ofm demo ran in an empty folder"
if ! command -v pkg-config >/dev/null 2>&1 || ! command -v cc >/dev/null 2>&1; then
  echo "packages: the C program built against the package skipped (needs pkg-config and cc)"
  note skipped "packages: pkg-config build (no pkg-config or cc)"
else
  cat >"$work/use.c" <<'C'
#include <stdio.h>
#include "ofm/c3d.h"
#include "ofm/capi.h"
int main(int argc, char **argv)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (argc != 2 || ofm_c3d_read(argv[1], &c, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("%zu frames\n", ofm_capi_c3d_nframes(c));
    ofm_c3d_free(c);
    return 0;
}
C
  # shellcheck disable=SC2046
  cc -std=c11 -o "$work/use" "$work/use.c" \
    $(PKG_CONFIG_PATH="$top/lib/pkgconfig" pkg-config --cflags --libs --static openofm) -static ||
    fail "a program does not build against the package (pkg-config openofm)"
  frames=$("$work/use" "$work/linux-run/ofm-demo/dynamic-v1.0.c3d") || fail "the program built against the package failed"
  echo "packages: a C program built with \`pkg-config --cflags --libs openofm\` from the package reads the demo trial: $frames"
fi
echo "packages: Linux archive checked in $(( $(date +%s) - start )) s"
note ran "packages: Linux .tar.gz"

# ---- Windows (MinGW-w64 cross build, run under Wine) -------------------------
start=$(date +%s)
# Wine: wine64 on PATH, else Debian's ${OFM_WINE_DIR:-/usr/lib/wine}/wine64
wine=""
for w in wine64 "${OFM_WINE_DIR:-/usr/lib/wine}/wine64"; do
  if command -v "$w" >/dev/null 2>&1; then wine=$(command -v "$w"); break; fi
done
why=""
[ -f cmake/mingw-w64.cmake ] || why="no cmake/mingw-w64.cmake"
command -v x86_64-w64-mingw32-gcc >/dev/null 2>&1 || why="${why:+$why, }no x86_64-w64-mingw32-gcc"
[ -n "$wine" ] || why="${why:+$why, }no wine64"
if [ -n "$why" ]; then
  echo "packages: Windows zip skipped ($why; Debian: gcc-mingw-w64-x86-64, wine64)"
  note skipped "packages: Windows zip ($why)"
  exit 0
fi
# its own build folder with only what the zip holds (no tests, no benchmarks:
# cpack builds every target of the folder it packs)
cmake --toolchain cmake/mingw-w64.cmake -S . -B build-win-pkg -DCMAKE_BUILD_TYPE=Release \
  -DOFM_TESTS=OFF -DOFM_BENCH=OFF >"$work/win-cmake.log" 2>&1 ||
  { cat "$work/win-cmake.log"; fail "configure the MinGW build"; }
cmake --build build-win-pkg -j"$(nproc 2>/dev/null || echo 2)" >"$work/win-build.log" 2>&1 ||
  { tail -n 30 "$work/win-build.log"; fail "the MinGW build"; }
winbuild=build-win-pkg
(cd "$winbuild" && cpack -G ZIP -B "$work/pkg" >"$work/cpack-win.log" 2>&1) || { cat "$work/cpack-win.log"; fail "cpack (Windows)"; }
zip=$(ls "$work"/pkg/openofm-*-win64.zip 2>/dev/null) || fail "no openofm-*-win64.zip made"
mkdir "$work/win" "$work/win-run"
/usr/bin/python3 -m zipfile -e "$zip" "$work/win"
wtop=$(ls -d "$work"/win/openofm-*-win64)
for f in bin/ofm.exe bin/ofm.dll lib/libofm.dll.a include/ofm/model.h share/doc/openofm/README.md \
         share/doc/openofm/LICENSE; do
  [ -e "$wtop/$f" ] || fail "$(basename "$zip") lacks $f"
done
# the DLLs ofm.exe and ofm.dll import must be Windows' own (no MinGW runtime to ship)
for f in bin/ofm.exe bin/ofm.dll; do
  deps=$(x86_64-w64-mingw32-objdump -p "$wtop/$f" | sed -n 's/^\tDLL Name: //p' | tr '\n' ' ')
  for d in $deps; do
    case $(echo "$d" | tr 'A-Z' 'a-z') in
      kernel32.dll|msvcrt.dll|shell32.dll|advapi32.dll|user32.dll|api-ms-win-*) ;;
      *) fail "$f imports $d, which the zip does not ship" ;;
    esac
  done
  echo "packages: $f imports: $deps"
done
export WINEPREFIX="$work/wineprefix" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
mkdir -p "$WINEPREFIX"
(cd "$work/win-run" && "$wine" "$wtop/bin/ofm.exe" demo >"$work/wdemo.log" 2>&1) || { cat "$work/wdemo.log"; fail "ofm.exe demo under Wine"; }
[ -f "$work/win-run/ofm-demo/dynamic-v1.0.c3d" ] || { cat "$work/wdemo.log"; fail "ofm.exe demo wrote no ofm-demo/dynamic-v1.0.c3d"; }
echo "packages: $(basename "$zip"): ofm.exe demo ran under Wine in an empty folder: $(grep -c . "$work/wdemo.log") lines of output"
# the demo's outputs (C3D, CSV, calibrations) from both archives, byte for byte
same=0
for f in "$work"/linux-run/ofm-demo/*; do
  b=$(basename "$f")
  [ -f "$work/win-run/ofm-demo/$b" ] || fail "ofm.exe demo did not write $b"
  cmp -s "$f" "$work/win-run/ofm-demo/$b" || fail "ofm-demo/$b differs between the Linux and the Windows package"
  same=$((same + 1))
done
echo "packages: the $same files of ofm-demo/ are byte-identical from the Linux and the Windows package"
echo "packages: Windows zip checked in $(( $(date +%s) - start )) s"
note ran "packages: Windows .zip under Wine"
