"""Arguments the C library cannot take are refused in Python, before ctypes
silently mangles them: a path or a value with an embedded NUL (C stops at
it: 'dynamic.c3d\\0zzz' opened dynamic.c3d) raises ValueError; a frame
number ctypes would wrap (2**64 becomes 0) or the C code would overflow
with (2**63 - 1) raises ValueError, a non-integer TypeError; and
dynamic_to_files() refuses c3d and csv naming one file (the CSV replaced
the C3D, both "written").

Runs on the synthetic demo trial written by `ofm demo` (OFM_CLI), so no
shared data is needed; skipped without numpy, the library or the CLI.
"""
import os
import shutil
import subprocess
import tempfile
import unittest

try:
    import numpy as np
except ImportError:  # pragma: no cover
    np = None

openofm = None
_import_error = None
if np is not None:
    try:
        import openofm
    except Exception as e:  # library missing: skip, do not fail
        _import_error = e

CLI = os.environ.get("OFM_CLI")


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
class TestFrameNumbers(unittest.TestCase):
    def setUp(self):
        self.a = np.arange(30, dtype=float).reshape(10, 3)

    def test_ordinary_numbers_work(self):
        r = openofm.rmse(self.a, 1, self.a, 1)
        self.assertEqual([k["n"] for k in r], [10, 10, 10])
        self.assertEqual([k["rmse"] for k in r], [0.0, 0.0, 0.0])
        r = openofm.rmse(self.a, np.int64(5), self.a, np.int32(5))
        self.assertEqual(r[0]["n"], 10)
        r = openofm.rmse(self.a, 2 ** 31 - 1, self.a, -(2 ** 31) + 1)
        self.assertEqual(r[0]["n"], 0)  # no frame in common

    def test_huge_numbers_raise(self):
        for bad in (2 ** 63 - 1, 2 ** 64, -(2 ** 63), 2 ** 31, -(2 ** 31)):
            with self.assertRaises(ValueError, msg=bad):
                openofm.rmse(self.a, bad, self.a, 0)
            with self.assertRaises(ValueError, msg=bad):
                openofm.rmse(self.a, 0, self.a, bad)

    def test_non_integers_raise(self):
        for bad in (1.5, 2.0, "3", None, True, np.float64(4)):
            with self.assertRaises(TypeError, msg=repr(bad)):
                openofm.rmse(self.a, bad, self.a, 0)


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
@unittest.skipIf(not CLI, "OFM_CLI not set (the demo writes the trials)")
class TestPaths(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        d = os.path.join(cls.tmp, "demo")
        subprocess.run([CLI, "demo", d, "--model", "1.0"], check=True,
                       stdout=subprocess.DEVNULL)
        cls.static = os.path.join(d, "static.c3d")
        cls.dynamic = os.path.join(d, "dynamic.c3d")
        cls.cal = openofm.static(cls.static)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_nul_in_paths(self):
        nul = self.dynamic + "\0zzz"
        for call in (lambda: openofm.read_c3d(nul),
                     lambda: openofm.read_c3d(os.fsencode(nul)),
                     lambda: openofm.static(self.static + "\0"),
                     lambda: openofm.dynamic(nul, self.cal),
                     lambda: openofm.process(self.static, nul),
                     lambda: openofm.dynamic_to_files(nul, self.cal, csv=self.tmp + "/x.csv"),
                     lambda: openofm.dynamic_to_files(self.dynamic, self.cal,
                                                      c3d=self.tmp + "/o.c3d\0.csv"),
                     lambda: openofm.Calibration.load(self.tmp + "/c.calib\0"),
                     lambda: self.cal.save(self.tmp + "/c.calib\0x"),
                     lambda: openofm.static(self.static, settings="s.yml\0")):
            with self.assertRaises(ValueError) as cm:
                call()
            self.assertIn("NUL", str(cm.exception))
        # nothing was written under a truncated name
        self.assertEqual(sorted(os.listdir(self.tmp)), ["demo"])

    def test_nul_in_values(self):
        with self.assertRaises(ValueError):
            openofm.static(self.static, RKneeWidth="90\0 100")
        with self.assertRaises(ValueError):
            openofm.static(self.static, version="1.0\0garbage")
        with self.assertRaises(ValueError):
            openofm.dynamic(self.dynamic, self.cal, **{"MarkerDiameter\0x": 14})

    def test_outputs_equal_to_each_other(self):
        out = os.path.join(self.tmp, "both.out")
        for c3d, csv in ((out, out), (out, os.path.join(self.tmp, ".", "both.out")),
                         (out, os.path.join(self.tmp, "demo", "..", "both.out"))):
            with self.assertRaises(ValueError) as cm:
                openofm.dynamic_to_files(self.dynamic, self.cal, c3d=c3d, csv=csv)
            self.assertIn("same file", str(cm.exception))
        self.assertFalse(os.path.exists(out))
        # an existing file and a hard link to it
        with open(out, "w") as f:
            f.write("keep")
        link = os.path.join(self.tmp, "link.out")
        os.link(out, link)
        with self.assertRaises(ValueError):
            openofm.dynamic_to_files(self.dynamic, self.cal, c3d=out, csv=link)
        with open(out) as f:
            self.assertEqual(f.read(), "keep")
        os.remove(out)
        os.remove(link)
        # distinct outputs still work, and the input is never an output
        oc, ov = os.path.join(self.tmp, "w.c3d"), os.path.join(self.tmp, "w.csv")
        openofm.dynamic_to_files(self.dynamic, self.cal, c3d=oc, csv=ov)
        self.assertTrue(os.path.getsize(oc) > 0 and os.path.getsize(ov) > 0)
        with self.assertRaises(openofm.OFMError):
            openofm.dynamic_to_files(self.dynamic, self.cal, csv=self.dynamic)
        os.remove(oc)
        os.remove(ov)


if __name__ == "__main__":
    unittest.main()
