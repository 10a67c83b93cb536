#!/usr/bin/env bash
# tests/check.sh [STAGE...] — the whole test run, as CI does it, stage by
# stage (all of them, in this order, when none is named):
#   release   release build + ctest (build/)
#   python    the Python package pip-installed into a fresh venv and tested
#             from outside the checkout (tests/stage_python_install.sh)
#   packages  the release archives (cpack): Linux .tar.gz and Windows .zip,
#             each unpacked into an empty folder running `ofm demo`
#             (tests/stage_packages.sh)
#   sanitize  AddressSanitizer + UndefinedBehaviorSanitizer build + ctest
#             (build-san/; clang, else the system cc)
#   fuzz      a bounded libFuzzer run of every fuzz target (build-fuzz/,
#             clang only), OFM_FUZZ_SECONDS per target (default 60)
#   windows   MinGW-w64 cross build, C tests and CLI tests under Wine, byte
#             identity with Linux (tests/windows_check.sh)
# Only cmake, a C compiler and bash are needed: a missing optional tool
# (python3-venv, python3-build, mkoctfile/octave-cli, clang, MinGW-w64,
# Wine, rsvg-convert, chromium, ...) skips its step with a message, and the
# run ends with one line saying what ran and what was skipped and why
# ("check.sh: passed: ...; skipped: ..."), also when a stage fails.
# Tests that need ../shared (or $OFM_SHARED) report themselves skipped
# without it.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
stages=${*:-release python packages sanitize fuzz windows}
for s in $stages; do
  case $s in
    release|python|packages|sanitize|fuzz|windows) ;;
    *) echo "check.sh: unknown stage '$s' (release python packages sanitize fuzz windows)"; exit 2 ;;
  esac
done

# what ran and what was skipped: stage scripts append "ran|TEXT" and
# "skipped|TEXT (why)" lines to $OFM_CHECK_SUMMARY
OFM_CHECK_SUMMARY=$(mktemp)
export OFM_CHECK_SUMMARY
current=""
note() { echo "$1|$2" >> "$OFM_CHECK_SUMMARY"; }
summary() {
  local rc=$?
  local ran skipped
  ran=$(sed -n 's/^ran|//p' "$OFM_CHECK_SUMMARY" | paste -sd ';' - | sed 's/;/; /g')
  skipped=$(sed -n 's/^skipped|//p' "$OFM_CHECK_SUMMARY" | paste -sd ';' - | sed 's/;/; /g')
  rm -f "$OFM_CHECK_SUMMARY"
  if [ $rc -eq 0 ]; then
    echo "check.sh: passed: ${ran:-nothing}; skipped: ${skipped:-nothing}"
  else
    echo "check.sh: FAILED in stage ${current:-?}; passed before it: ${ran:-nothing}; skipped: ${skipped:-nothing}"
  fi
}
trap summary EXIT

# ctest's tests that skipped themselves (exit 77) or a part (a line
# "skipped ..." in their output), from its log, as summary lines
ctest_skips() { # BUILD_DIR LABEL
  local log=$1/Testing/Temporary/LastTest.log
  [ -f "$log" ] || return 0
  awk -v label="$2" '
    /^[0-9]+\/[0-9]+ Testing: / { name = $3; out = 0; next }
    /^Output:/ { out = 1; next }
    /^<end of output>/ { out = 0; next }
    out && /(^|[^a-z])skipped[ :(]/ && !/\.\.\. skipped .OFM_EXPECT_INSTALLED/ {
      line = $0; gsub(/\|/, "/", line); sub(/^[ \t]+/, "", line); sub(/^skipped:? */, "", line)
      if (!seen[name]++) printf "skipped|%s %s: %s\n", label, name, substr(line, 1, 160)
    }' "$log" >> "$OFM_CHECK_SUMMARY"
}

has() { command -v "$1" >/dev/null 2>&1; }

for stage in $stages; do
  current=$stage
  case $stage in
  release)
    echo "== release build and tests"
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
    cmake --build build -j"$jobs"
    ctest --test-dir build --output-on-failure -j"$jobs" | tee build/check-ctest.log
    ctest_skips build ctest
    note ran "release build + ctest ($(sed -n 's/.* tests failed out of //p' build/check-ctest.log) tests)"
    ;;
  python)
    echo "== Python package: pip install into a fresh venv, tests from outside the checkout"
    bash tests/stage_python_install.sh
    ;;
  packages)
    echo "== release packages: cpack, unpack into an empty folder, ofm demo (Linux; Windows under Wine)"
    bash tests/stage_packages.sh
    ;;
  sanitize)
    echo "== sanitizer build and tests (ASan + UBSan)"
    san_cc=cc
    if has clang; then san_cc=clang; else
      note skipped "clang for the sanitizer build (no clang: built with cc instead)"
    fi
    CC=$san_cc cmake -S . -B build-san -DCMAKE_BUILD_TYPE=Debug -DOFM_SANITIZE=ON -DOFM_BENCH=OFF
    cmake --build build-san -j"$jobs"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir build-san --output-on-failure -j"$jobs"
    note ran "ASan+UBSan build + ctest ($san_cc)"
    ;;
  fuzz)
    if ! has clang; then
      echo "== fuzzing skipped: no clang (Debian: clang; libFuzzer comes with it)"
      note skipped "fuzzing (no clang)"
    elif [ -z "$(ls fuzz/fuzz_*.c 2>/dev/null)" ]; then
      echo "== fuzzing skipped: no fuzz/fuzz_*.c"
      note skipped "fuzzing (no fuzz targets)"
    else
      echo "== fuzzing (libFuzzer, ${OFM_FUZZ_SECONDS:-60} s per target)"
      CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug -DOFM_FUZZ=ON -DOFM_TESTS=OFF -DOFM_BENCH=OFF
      cmake --build build-fuzz -j"$jobs"
      n=0
      for src in fuzz/fuzz_*.c; do
        name=$(basename "$src" .c)
        echo "-- fuzz target $name (${OFM_FUZZ_SECONDS:-60} s)"
        work=$(mktemp -d)
        seeds=fuzz/corpus/$name
        [ -d "$seeds" ] && cp -r "$seeds"/. "$work"/ 2>/dev/null || true
        ./build-fuzz/fuzz/"$name" -max_total_time="${OFM_FUZZ_SECONDS:-60}" -max_len=65536 \
          -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "$work" 2>&1 | tail -n 12
        rm -rf "$work"
        n=$((n + 1))
      done
      note ran "fuzzing ($n targets, ${OFM_FUZZ_SECONDS:-60} s each)"
    fi
    ;;
  windows)
    echo "== windows build and tests (MinGW-w64 + Wine)"
    # Cross-build, every C test under Wine, byte identity with build/ofm, CLI
    # tests through Wine; skipped with a message without the cross compiler or
    # Wine. Measured on the 2-core machine (load 24): 246 s from scratch (cross-
    # build 141 s, Wine prefix 16 s, C tests 45 s, identity 2 s, CLI tests 42 s).
    bash tests/windows_check.sh
    ;;
  esac
done
current=""
