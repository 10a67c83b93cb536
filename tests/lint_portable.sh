#!/bin/bash
# lint_portable.sh — the portability rules of the sources, checked:
#   - no OS header outside src/platform/ (unistd.h, sys/*.h, dirent.h,
#     pthread.h, signal.h, fnmatch.h, spawn.h, windows.h, io.h ...), and
#     none, nor system()/popen()/mkfifo()/open_memstream(), in tests/*.c
#     and bench/*.c (they are built for Windows and run under Wine);
#   - no compiler extension outside a portable macro: __attribute__ only in
#     include/ofm/error.h's OFM_PRINTF_LIKE (so MSVC can build the library);
#   - no libm call whose last bit differs between C libraries in the
#     library's numbers (sin, cos, atan2, asin, acos, atan, log, exp, pow,
#     hypot, fma: use src/util/detmath.h).
set -u
cd "${OFM_SOURCE_DIR:-$(dirname "$0")/..}" || exit 1
fail=0
os=$(grep -rnE '#include <(unistd|dirent|pthread|signal|fnmatch|spawn|windows|io|direct|fcntl|getopt_w)\.h>|#include <sys/' src | grep -v '^src/platform/')
if [ -n "$os" ]; then echo "OS header outside src/platform/:"; echo "$os"; fail=1; fi
# the test and benchmark programs too, as they run under Wine: the
# platform module, no shell
tos=$(grep -nE '#include <(unistd|dirent|pthread|signal|fnmatch|spawn|windows|io|direct|fcntl|getopt_w)\.h>|#include <sys/|\<(system|popen|fork|exec[lv]p?|mkfifo|open_memstream)\(' tests/*.c bench/*.c bench/*.h)
if [ -n "$tos" ]; then echo "OS header or shell call in a test or benchmark program (use src/platform/, test_run_cli, bench_util.h):"; echo "$tos"; fail=1; fi
attr=$(grep -rn '__attribute__\|__declspec\|__builtin_' src include | grep -v '^include/ofm/error.h:.*OFM_PRINTF_LIKE')
if [ -n "$attr" ]; then echo "compiler extension outside OFM_PRINTF_LIKE:"; echo "$attr"; fail=1; fi
m=$(grep -rnE '(^|[^_a-zA-Z0-9.>])(sin|cos|tan|atan2|asin|acos|atan|log|log10|log2|exp|exp2|pow|hypot|fma|cbrt)f?\(' src --include=*.c --include=*.h \
    | grep -v '^src/util/detmath\.' | grep -vE '^[^:]+:[0-9]+:\s*(\*|/\*|//)' | grep -vE '/\*.*\b(sin|cos|asin|atan2)\(.*\*/')
if [ -n "$m" ]; then echo "libm call (use src/util/detmath.h):"; echo "$m"; fail=1; fi
[ $fail -eq 0 ] && echo "portable: no OS header outside src/platform (nor a shell call in tests/*.c and bench/*.c), no bare compiler extension, no platform-dependent libm call"
exit $fail
