"""openofm.cycles() against an independent numpy recomputation.

The synthetic demo trial (ofm demo, v1.0, 330 frames at 100 Hz) gets
events written here through the C3D calls of the library (Right foot
strikes 5, 115, 225, foot offs 71, 181; Left strikes 60, 170, 280, foot
offs 126, 236). The expected curves
are recomputed from the output channels as read_c3d() gives them, with
np.interp over the frame numbers, the events converted from EVENT:TIMES
here (frame = round(time * rate) + 1), and NaN wherever a neighbouring
frame is invalid.
"""
import ctypes
import os
import subprocess
import tempfile
import unittest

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

EVENTS = [("Right", "Foot Strike", 5), ("Right", "Foot Off", 71), ("Right", "Foot Strike", 115),
          ("Right", "Foot Off", 181), ("Right", "Foot Strike", 225),
          ("Left", "Foot Strike", 60), ("Left", "Foot Off", 126), ("Left", "Foot Strike", 170),
          ("Left", "Foot Off", 236), ("Left", "Foot Strike", 280)]


def _write_with_events(src, dst):
    """Copy processed trial src to dst with EVENTS (gaps: tests/test_cycles.c)."""
    lib = _lib.lib
    lib.ofm_c3d_set_strings.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.c_size_t, ctypes.POINTER(ctypes.c_char_p),
                                        ctypes.c_void_p]
    lib.ofm_c3d_set_param.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p,
                                      ctypes.c_char_p, ctypes.c_int, ctypes.c_int,
                                      ctypes.POINTER(ctypes.c_int), ctypes.c_void_p,
                                      ctypes.c_void_p]
    lib.ofm_c3d_write.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]
    lib.ofm_c3d_point_index.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.ofm_c3d_point_index.restype = ctypes.c_long
    err = _lib.Error()
    h = ctypes.c_void_p()
    _lib.check(_lib.ofm_c3d_read(os.fsencode(src), ctypes.byref(h), ctypes.byref(err)), err)
    try:
        n = len(EVENTS)
        ctx = (ctypes.c_char_p * n)(*[e[0].encode() for e in EVENTS])
        lab = (ctypes.c_char_p * n)(*[e[1].encode() for e in EVENTS])
        times = (ctypes.c_float * (2 * n))()
        for i, e in enumerate(EVENTS):
            times[2 * i] = 0.0
            times[2 * i + 1] = (e[2] - 1) / 100.0
        dims = (ctypes.c_int * 2)(2, n)
        lib.ofm_c3d_remove_param.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
        for other in (b"USED", b"DESCRIPTIONS", b"SUBJECTS", b"ICON_IDS", b"GENERIC_FLAGS"):
            lib.ofm_c3d_remove_param(h, b"EVENT", other)   # replace the demo's events
        assert lib.ofm_c3d_set_strings(h, b"EVENT", b"CONTEXTS", n, ctx, ctypes.byref(err)) == 0
        assert lib.ofm_c3d_set_strings(h, b"EVENT", b"LABELS", n, lab, ctypes.byref(err)) == 0
        assert lib.ofm_c3d_set_param(h, b"EVENT", b"TIMES", b"", 4, 2, dims, times,
                                     ctypes.byref(err)) == 0
        _lib.check(lib.ofm_c3d_write(h, os.fsencode(dst), ctypes.byref(err)), err)
    finally:
        _lib.ofm_c3d_free(h)


def _expected(c3d, label, a, b, npts):
    """Channel `label` resampled from file frame a to b at npts points."""
    i = c3d.labels.index(label)
    x = c3d.points[:, i, :]                  # NaN = invalid
    frames = np.arange(c3d.first_frame, c3d.first_frame + x.shape[0])
    t = a + (b - a) * np.linspace(0.0, 1.0, npts)
    out = np.empty((npts, 3))
    for k in range(3):
        out[:, k] = np.interp(t, frames, x[:, k])
        lo = np.floor(t + 1e-9).astype(int) - c3d.first_frame
        hit = np.abs(t - np.round(t)) < 1e-7
        hi = np.minimum(lo + 1, x.shape[0] - 1)
        bad = ~hit & (np.isnan(x[lo, k]) | np.isnan(x[hi, k]))
        out[bad, k] = np.nan
        out[hit, k] = x[np.round(t[hit]).astype(int) - c3d.first_frame, k]
    return out


@unittest.skipIf(openofm is None or not os.environ.get("OFM_CLI"),
                 "needs numpy, libofm and OFM_CLI")
class CyclesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        subprocess.run([os.environ["OFM_CLI"], "demo", os.path.join(d, "demo"), "--version",
                        "1.0", "--pig", "off"], check=True, stdout=subprocess.DEVNULL)
        cls.walk = os.path.join(d, "walk.c3d")
        _write_with_events(os.path.join(d, "demo", "dynamic-v1.0.c3d"), cls.walk)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_against_numpy(self):
        c3d = openofm.read_c3d(self.walk)
        ev = c3d.parameters["EVENT"]
        times = np.asarray(ev["TIMES"], dtype=float).reshape(-1, 2)
        frames = np.round((times[:, 0] * 60 + times[:, 1]) * c3d.rate).astype(int) + 1
        strikes = {}
        for ctx, lab, fr in zip(ev["CONTEXTS"], ev["LABELS"], frames):
            if lab.strip() == "Foot Strike":
                strikes.setdefault(ctx.strip(), []).append(int(fr))
        self.assertEqual(strikes["Right"], [5, 115, 225])
        for npts in (101, 51):
            res = openofm.cycles([self.walk], points=npts)
            self.assertEqual(res["points"], npts)
            self.assertEqual(res["version"], "1.0")
            self.assertEqual(len(res["cycles"]), 4)
            worst = 0.0
            for cy in res["cycles"]:
                s = sorted(strikes[cy["side"]])
                a, b = s[cy["cycle"] - 1], s[cy["cycle"]]
                self.assertEqual((cy["foot_strike"], cy["next_foot_strike"]), (a, b))
                self.assertAlmostEqual(cy["stride_time"], (b - a) / 100.0, places=12)
                self.assertAlmostEqual(cy["cadence"], 120.0 / ((b - a) / 100.0), places=9)
                self.assertAlmostEqual(cy["foot_off_pct"], 60.0, places=9)
                for ch, curve in cy["curves"].items():
                    want = _expected(c3d, cy["side"][0] + ch, a, b, npts)
                    self.assertEqual(curve.shape, (npts, 3))
                    np.testing.assert_array_equal(np.isnan(curve), np.isnan(want))
                    ok = ~np.isnan(want)
                    if ok.any():
                        worst = max(worst, float(np.max(np.abs(curve[ok] - want[ok]))))
                # discrete at foot strike is the strike frame's sample
                x = c3d.points[:, c3d.labels.index(cy["side"][0] + "FFHFA"), :]
                np.testing.assert_allclose(cy["discrete"]["FFHFA"]["at_foot_strike"],
                                           x[a - c3d.first_frame], rtol=0, atol=1e-12)
                seg = x[a - 1:cy["foot_off"]]
                np.testing.assert_allclose(cy["discrete"]["FFHFA"]["stance_range"],
                                           seg.max(axis=0) - seg.min(axis=0), atol=1e-12)
            # floats in the file are single precision: agreement to 1e-9
            self.assertLess(worst, 1e-9)
            # mean and SD per side over the two cycles of each side
            for side in ("Left", "Right"):
                cs = [c["curves"]["HFTBA"] for c in res["cycles"] if c["side"] == side]
                np.testing.assert_allclose(res["mean"][side]["HFTBA"], np.mean(cs, axis=0),
                                           atol=1e-9)
                np.testing.assert_allclose(res["sd"][side]["HFTBA"],
                                           np.std(cs, axis=0, ddof=1), atol=1e-9)
                self.assertEqual(res["n"][side]["HFTBA"], 2)
            self.assertEqual(res["excluded"], [])

    def test_bad_points(self):
        with self.assertRaises(ValueError):
            openofm.cycles([self.walk], points=1)
        with self.assertRaises(openofm.OFMError):
            openofm.cycles([os.path.join(self.tmp.name, "missing.c3d")])


if __name__ == "__main__":
    unittest.main()
