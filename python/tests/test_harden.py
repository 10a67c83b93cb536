"""The Python package refuses what `ofm` refuses, with the documented codes
(docs/python.md): an unusable EVENT group is OFMError code 4 from events()
and cycles(); dynamic() with another model version than the calibration's
is code 2 and an option the calibration fixes is an OFMWarning; one file
given twice to cycles() is code 2, two trials of one name from two folders
get two names; the cycle tables' text cells that a spreadsheet would run
as formulas are neutralised, and Python's csv module reads them back.

Inputs are made from the synthetic demo trial (`ofm demo`). Skipped without
numpy, the shared library or OFM_CLI."""
import csv
import ctypes
import os
import shutil
import subprocess
import tempfile
import unittest
import warnings

try:
    import numpy as np
except ImportError:  # pragma: no cover
    np = None

openofm = None
if np is not None:
    try:
        import openofm
        from openofm import _lib
    except Exception:  # library missing: skip
        openofm = None

# Right strikes 5, 115, 225 (offs 71, 181); Left 60, 170, 280 (offs 126, 236)
EVENTS = [("Right", "Foot Strike", 5), ("Right", "Foot Off", 71), ("Right", "Foot Strike", 115),
          ("Right", "Foot Off", 181), ("Right", "Foot Strike", 225),
          ("Left", "Foot Strike", 60), ("Left", "Foot Off", 126), ("Left", "Foot Strike", 170),
          ("Left", "Foot Off", 236), ("Left", "Foot Strike", 280)]


def _write_events(src, dst, times=None):
    """Copy processed trial src to dst with EVENTS; times (seconds, one per
    event) replace theirs when given (a NaN makes the group unusable)."""
    lib = _lib.lib
    lib.ofm_c3d_set_strings.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.c_size_t, ctypes.POINTER(ctypes.c_char_p),
                                        ctypes.c_void_p]
    lib.ofm_c3d_set_param.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p,
                                      ctypes.c_char_p, ctypes.c_int, ctypes.c_int,
                                      ctypes.POINTER(ctypes.c_int), ctypes.c_void_p,
                                      ctypes.c_void_p]
    lib.ofm_c3d_write.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]
    lib.ofm_c3d_remove_param.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
    err = _lib.Error()
    h = ctypes.c_void_p()
    _lib.check(_lib.ofm_c3d_read(os.fsencode(src), ctypes.byref(h), ctypes.byref(err)), err)
    try:
        n = len(EVENTS)
        ctx = (ctypes.c_char_p * n)(*[e[0].encode() for e in EVENTS])
        lab = (ctypes.c_char_p * n)(*[e[1].encode() for e in EVENTS])
        t = (ctypes.c_float * (2 * n))()
        for i, e in enumerate(EVENTS):
            t[2 * i] = 0.0
            t[2 * i + 1] = times[i] if times is not None else (e[2] - 1) / 100.0
        dims = (ctypes.c_int * 2)(2, n)
        for other in (b"USED", b"DESCRIPTIONS", b"SUBJECTS", b"ICON_IDS", b"GENERIC_FLAGS"):
            lib.ofm_c3d_remove_param(h, b"EVENT", other)
        assert lib.ofm_c3d_set_strings(h, b"EVENT", b"CONTEXTS", n, ctx, ctypes.byref(err)) == 0
        assert lib.ofm_c3d_set_strings(h, b"EVENT", b"LABELS", n, lab, ctypes.byref(err)) == 0
        assert lib.ofm_c3d_set_param(h, b"EVENT", b"TIMES", b"", 4, 2, dims, t,
                                     ctypes.byref(err)) == 0
        _lib.check(lib.ofm_c3d_write(h, os.fsencode(dst), ctypes.byref(err)), err)
    finally:
        _lib.ofm_c3d_free(h)


@unittest.skipIf(openofm is None or not os.environ.get("OFM_CLI"),
                 "needs numpy, libofm and OFM_CLI")
class HardenTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        d = os.path.join(cls.tmp, "demo")
        subprocess.run([os.environ["OFM_CLI"], "demo", d, "--model", "1.0"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.static = os.path.join(d, "static.c3d")
        cls.dynamic = os.path.join(d, "dynamic.c3d")
        cls.walk = os.path.join(cls.tmp, "walk.c3d")
        _write_events(os.path.join(d, "dynamic-v1.0.c3d"), cls.walk)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    # ---- 1. documented codes
    def test_unusable_events_are_code_4(self):
        bad = os.path.join(self.tmp, "nan_event.c3d")
        times = [(e[2] - 1) / 100.0 for e in EVENTS]
        times[1] = float("nan")
        _write_events(os.path.join(self.tmp, "demo", "dynamic-v1.0.c3d"), bad, times)
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.cycles([bad])
        self.assertEqual(cm.exception.code, 4)
        self.assertIn("EVENT:TIMES", str(cm.exception))
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.events(bad)
        self.assertEqual(cm.exception.code, 4)

    # ---- 2. what the calibration fixes
    def test_dynamic_refuses_another_version(self):
        cal = openofm.static(self.static)
        self.assertEqual(cal.version, "1.0")
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.dynamic(self.dynamic, cal, version="1.1")
        self.assertEqual(cm.exception.code, 2)
        self.assertIn("recalibrate", str(cm.exception))
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.dynamic_to_files(self.dynamic, cal, csv=os.path.join(self.tmp, "v11.csv"),
                                     version="1.1")
        self.assertEqual(cm.exception.code, 2)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "v11.csv")))

    def test_dynamic_warns_of_fixed_options(self):
        cal = openofm.static(self.static, RHindFootFlat=False)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            ours = openofm.dynamic(self.dynamic, cal, RHindFootFlat=True)
        text = " ".join(str(x.message) for x in w)
        self.assertIn("RHindFootFlat", text)
        self.assertIn("fixed by the calibration", text)
        # kept as the calibration has it: the same outputs as without it
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            plain = openofm.dynamic(self.dynamic, cal)
        np.testing.assert_array_equal(ours["RHFTBA"], plain["RHFTBA"])
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            openofm.dynamic(self.dynamic, cal, RHindFootFlat=False)
        self.assertFalse([x for x in w if "fixed by the calibration" in str(x.message)])

    # ---- 3. subject values no subject has: code 5, as `ofm process --set`
    def test_impossible_pig_and_kinetics_values(self):
        for kv in ({"Bodymass": -70}, {"Bodymass": 1e-300}, {"LSoleDelta": 1e9},
                   {"PiGMarkerDiameter": -14}, {"RAsisTrocanterDistance": 1e9}):
            with self.assertRaises(openofm.OFMError, msg=str(kv)) as cm:
                openofm.process(self.static, self.dynamic, **kv)
            self.assertEqual(cm.exception.code, 5, str(kv))
            self.assertIn(next(iter(kv)), str(cm.exception))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = openofm.process(self.static, self.dynamic, Bodymass=70,
                                  RAsisTrocanterDistance=-35.68)
        self.assertIn("LKneeAngles", out)

    def test_nul_in_a_path(self):
        with self.assertRaises(ValueError):
            openofm.events(self.walk + "\0x")
        with self.assertRaises(ValueError):
            openofm.cycles([self.walk + "\0x"])

    # ---- 5. one file once; one name from two folders
    def test_cycles_same_file_twice(self):
        other = os.path.join(self.tmp, "demo", "..", "walk.c3d")
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.cycles([self.walk, other])
        self.assertEqual(cm.exception.code, 2)
        self.assertIn("given twice", str(cm.exception))

    def test_cycles_names_from_the_session(self):
        paths = []
        for s in ("S1", "S2"):
            os.makedirs(os.path.join(self.tmp, "names", s), exist_ok=True)
            paths.append(os.path.join(self.tmp, "names", s, "walk.c3d"))
            shutil.copy(self.walk, paths[-1])
        r = openofm.cycles(paths)
        self.assertEqual(r["trials"], ["S1/walk.c3d", "S2/walk.c3d"])
        self.assertEqual({c["trial"] for c in r["cycles"]}, {"S1/walk.c3d", "S2/walk.c3d"})

    # ---- 8. CSV cells a spreadsheet would run
    def test_csv_cells_read_back(self):
        d = os.path.join(self.tmp, "formulas")
        os.makedirs(d, exist_ok=True)
        names = ["=HYPERLINK(1).c3d", "+1.c3d", "-cmd.c3d", "@SUM(1,2).c3d", "a,b.c3d",
                 'q"uote.c3d']
        if os.name == "posix":  # names Windows does not allow
            names += ["\tTAB.c3d", "\rCR.c3d"]
        paths = [os.path.join(d, n) for n in names]
        for p in paths:
            shutil.copy(self.walk, p)
        out = os.path.join(self.tmp, "formulas.csv")
        disc = os.path.join(self.tmp, "formulas_disc.csv")
        subprocess.run([os.environ["OFM_CLI"], "cycles"] + paths + ["-o", out, "--discrete", disc],
                       check=True, stderr=subprocess.DEVNULL)
        for f in (out, disc):
            with open(f, newline="") as fh:
                rows = list(csv.reader(fh))
            self.assertEqual(len({len(r) for r in rows}), 1, f)   # every row 7 cells
            trials = {r[0] for r in rows[1:]} - {"all"}
            want = {("'" + n) if n[0] in "=+-@\t\r" else n for n in names}
            self.assertEqual(trials, want, f)
            values = [float(r[6]) for r in rows[1:] if r[6]]
            self.assertTrue(any(v < 0 for v in values))   # negatives stay numbers


if __name__ == "__main__":
    unittest.main()
