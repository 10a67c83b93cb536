#!/usr/bin/env bash
# tests/stage_python_install.sh — the Python package as a user installs it
# (tests/check.sh runs it after the release build):
#   1. `pip install --no-build-isolation ./python` into a fresh
#      `/usr/bin/python3 -m venv --system-site-packages` venv (offline:
#      --no-index; setuptools and wheel from the venv / Debian);
#   2. python/tests run with that venv's python from an empty folder outside
#      the checkout, with no PYTHONPATH and no OFM_LIBRARY, and
#      OFM_EXPECT_INSTALLED making test_install check the package and its
#      library were the installed ones;
#   3. `python3 -m build --wheel --no-isolation` makes a wheel holding the
#      library and the licence.
# Exits 0 with a "skipped" line when python3-venv / setuptools / wheel /
# numpy are missing; the wheel step is skipped with a line without
# python3-build. Each module is looked for from an empty folder: from the
# repository root, the CMake build/ folder imports as a namespace package
# named build, and `import build` would succeed without python3-build.
# Under tests/check.sh the outcome goes to its summary ($OFM_CHECK_SUMMARY).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
py=/usr/bin/python3
note() { [ -z "${OFM_CHECK_SUMMARY:-}" ] || echo "$1|$2" >> "$OFM_CHECK_SUMMARY"; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# module M importable as a real module (not a folder of the current one)
has_module() { (cd "$work" && "$py" -c "import $1" 2>/dev/null); }
if [ ! -x "$py" ]; then
  echo "python install stage skipped: no $py (Debian: python3)"
  note skipped "python install stage (no $py)"
  exit 0
fi
missing=""
for m in venv ensurepip setuptools wheel numpy; do
  has_module "$m" || missing="$missing $m"
done
if [ -n "$missing" ]; then
  echo "python install stage skipped: no module${missing} (Debian: python3-venv python3-setuptools python3-wheel python3-numpy)"
  note skipped "python install stage (no module${missing})"
  exit 0
fi
start=$(date +%s)
"$py" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install -q --no-index --no-build-isolation ./python
echo "python install: pip install ./python into $work/venv: ok"
mkdir "$work/elsewhere"
if ! (cd "$work/elsewhere" &&
  env -u PYTHONPATH -u OFM_LIBRARY OFM_EXPECT_INSTALLED="$work/venv" OFM_CLI="$repo/build/ofm" \
    "$work/venv/bin/python" -m unittest discover -s "$repo/python/tests" -t "$repo/python/tests" \
    >"$work/tests.log" 2>&1); then
  cat "$work/tests.log"
  echo "python install: the tests of the installed package FAILED"
  exit 1
fi
echo "python install: python/tests against the installed package, from $work/elsewhere: $(tail -n 3 "$work/tests.log" | tr '\n' ' ')"
(cd "$work/elsewhere" &&
  env -u PYTHONPATH -u OFM_LIBRARY "$work/venv/bin/python" -c \
    "import openofm, openofm._lib as l; print('python install: import openofm from', openofm.__file__, 'library', l.library_path)")
if has_module "build.__main__"; then
  (cd python && "$py" -m build --wheel --no-isolation --outdir "$work/dist" >"$work/build.log" 2>&1) ||
    { tail -n 20 "$work/build.log"; exit 1; }
  whl=$(ls "$work"/dist/openofm-*.whl)
  "$py" - "$whl" <<'PY'
import sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
names = z.namelist()
for need in ("openofm/__init__.py", "openofm/_lib.py", "openofm/libofm.so", "openofm/LICENSE"):
    assert need in names, "%s lacks %s" % (sys.argv[1], need)
meta = [n for n in names if n.endswith(".dist-info/METADATA")]
assert meta and "License: MIT" in z.read(meta[0]).decode(), "wheel metadata lacks License: MIT"
print("python install: wheel", sys.argv[1].rsplit("/", 1)[-1], "holds the library and the licence")
PY
  note ran "python install stage (venv, tests from outside, wheel)"
else
  echo "python install: wheel step skipped (no module build: Debian python3-build)"
  note ran "python install stage (venv, tests from outside)"
  note skipped "python wheel (no module build: python3-build)"
fi
echo "python install stage passed in $(( $(date +%s) - start )) s"
