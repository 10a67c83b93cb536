# tests/lib_cli.sh — the checks the CLI test scripts share; sourced
# (`. "$(dirname "${BASH_SOURCE[0]}")/lib_cli.sh"`), never run: its name is
# outside the tests/cli_*.sh that ctest and the Windows stage run. Two styles:
#   check 'EXPR'           EXPR evaluated; false: a FAIL line, fail=1
#   ok, bad MSG            a passed / failed check (counted in checks and
#                          failed; bad says FAIL: MSG on stderr)
#   run WANT CMD...        CMD with stdout to $RUN_DIR/out and stderr to
#                          $RUN_DIR/err (RUN_DIR: the current folder unless
#                          set); a check that it exits WANT, with the first
#                          lines of its stderr when not
#   has FILE TEXT [WHAT]   a check that FILE holds TEXT (FILE shown when not)
#   absent PATH [MSG]      a check that PATH does not exist
# A script ends with its own summary line and exit status from fail, or
# checks and failed.
fail=0
checks=0
failed=0
check() { if ! eval "$1"; then echo "FAIL: $1"; fail=1; fi; }
ok() { checks=$((checks + 1)); }
bad() { checks=$((checks + 1)); failed=$((failed + 1)); echo "FAIL: $*" >&2; }
run() {
    local want=$1 dir=${RUN_DIR:-.}
    shift
    "$@" >"$dir/out" 2>"$dir/err"
    local rc=$?
    if [ "$rc" -eq "$want" ]; then ok; else
        bad "exit $rc, wanted $want: $*"; sed 's/^/  stderr: /' "$dir/err" | head -5 >&2
    fi
}
has() { if grep -qF -- "$2" "$1"; then ok; else bad "${3:-$1} lacks '$2'"; cat "$1" >&2; fi; }
absent() { if [ -e "$1" ]; then bad "${2:-$1 exists}"; else ok; fi; }
