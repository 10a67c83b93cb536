#!/usr/bin/env bash
# tests/check.sh — the whole test run, as CI does it:
#   1. release build + ctest (build/)
#   2. AddressSanitizer + UndefinedBehaviorSanitizer build + ctest (build-san/, clang or gcc)
#   1b. the Python package pip-installed into a fresh venv and tested from
#      outside the checkout (tests/stage_python_install.sh, ~25 s)
#   1c. the release archives (cpack): Linux .tar.gz and Windows .zip, each
#      unpacked into an empty folder running `ofm demo` (tests/stage_packages.sh)
#   4. windows build and tests (MinGW-w64 + Wine): cross-build, C tests and
#      CLI tests under Wine, byte identity with Linux (tests/windows_check.sh)
#   3. a bounded libFuzzer run of every fuzz target (build-fuzz/, clang only),
#      OFM_FUZZ_SECONDS per target (default 60).
# Tests that need ../shared (or $OFM_SHARED) report themselves skipped without it.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

echo "== release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== Python package: pip install into a fresh venv, tests from outside the checkout"
bash tests/stage_python_install.sh

echo "== release packages: cpack, unpack into an empty folder, ofm demo (Linux; Windows under Wine)"
bash tests/stage_packages.sh

echo "== sanitizer build and tests (ASan + UBSan)"
san_cc=cc
command -v clang >/dev/null 2>&1 && san_cc=clang
CC=$san_cc cmake -S . -B build-san -DCMAKE_BUILD_TYPE=Debug -DOFM_SANITIZE=ON -DOFM_BENCH=OFF
cmake --build build-san -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-san --output-on-failure -j"$jobs"

if command -v clang >/dev/null 2>&1 && [ -n "$(ls fuzz/fuzz_*.c 2>/dev/null)" ]; then
  echo "== fuzzing (libFuzzer, ${OFM_FUZZ_SECONDS:-60} s per target)"
  CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug -DOFM_FUZZ=ON -DOFM_TESTS=OFF -DOFM_BENCH=OFF
  cmake --build build-fuzz -j"$jobs"
  for src in fuzz/fuzz_*.c; do
    name=$(basename "$src" .c)
    echo "-- fuzz target $name (${OFM_FUZZ_SECONDS:-60} s)"
    work=$(mktemp -d)
    seeds=fuzz/corpus/$name
    [ -d "$seeds" ] && cp -r "$seeds"/. "$work"/ 2>/dev/null || true
    ./build-fuzz/fuzz/"$name" -max_total_time="${OFM_FUZZ_SECONDS:-60}" -max_len=65536 \
      -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "$work" 2>&1 | tail -n 12
    rm -rf "$work"
  done
else
  echo "== fuzzing skipped (needs clang and fuzz/fuzz_*.c)"
fi
echo "== windows build and tests (MinGW-w64 + Wine)"
# Cross-build, every C test under Wine, byte identity with build/ofm, CLI
# tests through Wine; skipped with a message without the cross compiler or
# Wine. Measured on the 2-core machine (load 24): 246 s from scratch (cross-
# build 141 s, Wine prefix 16 s, C tests 45 s, identity 2 s, CLI tests 42 s).
bash tests/windows_check.sh
echo "check.sh: all stages passed"
