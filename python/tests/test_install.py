"""How the package finds its C library (openofm/_lib.py).

- OFM_LIBRARY naming a missing file is an ImportError naming the file, not a
  silent fallback to another library;
- the file names looked for on each platform (ofm.dll on Windows);
- with OFM_EXPECT_INSTALLED=PREFIX (set by tests/check.sh's installed-package
  stage), the package imported is the one pip installed under PREFIX and the
  library it loaded is the one inside it, with no PYTHONPATH or OFM_LIBRARY.
"""
import os
import subprocess
import sys
import tempfile
import unittest

try:
    import numpy as np
except ImportError:  # pragma: no cover
    np = None


def _run_import(env_changes, code="import openofm"):
    env = dict(os.environ)
    env.update(env_changes)
    with tempfile.TemporaryDirectory() as d:
        return subprocess.run([sys.executable, "-c", code], cwd=d, env=env,
                              capture_output=True, text=True, timeout=60)


@unittest.skipIf(np is None, "numpy not installed")
class TestFindLibrary(unittest.TestCase):
    def test_missing_ofm_library_is_an_error(self):
        missing = os.path.join(tempfile.gettempdir(), "no-such-dir", "libofm.so")
        r = _run_import({"OFM_LIBRARY": missing})
        self.assertNotEqual(r.returncode, 0, r.stdout)
        self.assertIn("ImportError", r.stderr)
        self.assertIn("OFM_LIBRARY=" + missing + ": no such file", r.stderr)

    def test_unloadable_ofm_library_is_an_error(self):
        with tempfile.NamedTemporaryFile(suffix=".so", delete=False) as f:
            f.write(b"not a shared library")
        try:
            r = _run_import({"OFM_LIBRARY": f.name})
            self.assertNotEqual(r.returncode, 0, r.stdout)
            self.assertIn("OFM_LIBRARY=" + f.name + ": cannot load it", r.stderr)
        finally:
            os.unlink(f.name)

    def test_file_names_per_platform(self):
        try:
            from openofm import _lib
        except ImportError as e:
            self.skipTest("openofm not importable: %s" % e)
        self.assertEqual(_lib.library_names("win32"), ("ofm.dll", "libofm.dll"))
        self.assertEqual(_lib.library_names("linux")[0], "libofm.so")
        self.assertEqual(_lib.library_names("darwin")[0], "libofm.dylib")
        # the package folder comes first, with the platform's names
        first = list(_lib._candidates(_lib.library_names("win32")))[:2]
        pkg = os.path.dirname(os.path.abspath(_lib.__file__))
        self.assertEqual(first, [os.path.join(pkg, "ofm.dll"), os.path.join(pkg, "libofm.dll")])


@unittest.skipUnless(os.environ.get("OFM_EXPECT_INSTALLED"),
                     "OFM_EXPECT_INSTALLED not set (tests/check.sh sets it for the venv stage)")
class TestInstalled(unittest.TestCase):
    def test_package_and_library_come_from_the_install(self):
        prefix = os.path.realpath(os.environ["OFM_EXPECT_INSTALLED"])
        self.assertNotIn("PYTHONPATH", os.environ)
        self.assertNotIn("OFM_LIBRARY", os.environ)
        import openofm
        from openofm import _lib
        pkg = os.path.realpath(os.path.dirname(openofm.__file__))
        self.assertTrue(pkg.startswith(prefix + os.sep), pkg)
        self.assertEqual(os.path.dirname(os.path.realpath(_lib.library_path)), pkg)
        self.assertTrue(os.path.isfile(os.path.join(pkg, "LICENSE")))


if __name__ == "__main__":
    unittest.main()
