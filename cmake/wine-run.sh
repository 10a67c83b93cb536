#!/bin/sh
# cmake/wine-run.sh PROGRAM.exe [ARGS...] — run a cross-built Windows
# program under Wine, quietly, in a private Wine prefix (never ~/.wine):
# $OFM_WINEPREFIX, else a folder made once per user under ${TMPDIR:-/tmp}.
# The exit status is the program's.
WINE=${OFM_WINE:-}
if [ -z "$WINE" ]; then
  if command -v wine64 >/dev/null 2>&1; then WINE=wine64
  elif [ -x /usr/lib/wine/wine64 ]; then WINE=/usr/lib/wine/wine64
  elif command -v wine >/dev/null 2>&1; then WINE=wine
  else echo "wine-run.sh: no wine64 found" >&2; exit 127; fi
fi
if [ -z "${OFM_WINEPREFIX:-}" ]; then
  OFM_WINEPREFIX=${TMPDIR:-/tmp}/openofm-wineprefix-$(id -u)
fi
mkdir -p "$OFM_WINEPREFIX" || exit 127
export WINEPREFIX="$OFM_WINEPREFIX" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
# Wine turns Windows' UTF-16 file names into Unix ones with the Unix
# locale's character set: without a UTF-8 locale (LANG unset, as on a bare
# CI runner) a non-ASCII name cannot be made, unlike on Windows. Give Wine
# one when the caller's is not UTF-8.
case "${LC_ALL:-${LC_CTYPE:-${LANG:-}}}" in
  *UTF-8* | *utf8* | *UTF8* | *utf-8*) ;;
  *) export LC_ALL=C.UTF-8 ;;
esac
# Without address-space randomisation (setarch -R): now and then a start
# failed before the program ran, with status 1 and, under WINEDEBUG=-all,
# no message (5 times in about 10 passes of windows_check.sh's CLI tests;
# once seen: "wine: failed to map the shared user data: c0000018"). Debian's
# wine64 is linked at 0x7d000000 with no preloader; its heap starts a random
# distance (up to 32 MB) after it, and Windows' shared user data must go at
# 0x7ffe0000. -R fixes the layout: none in 9 passes since. The program's
# own status is unchanged.
if command -v setarch >/dev/null 2>&1 && setarch "$(uname -m)" -R true 2>/dev/null; then
  exec setarch "$(uname -m)" -R "$WINE" "$@"
fi
exec "$WINE" "$@"
