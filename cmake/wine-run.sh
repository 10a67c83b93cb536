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
exec "$WINE" "$@"
