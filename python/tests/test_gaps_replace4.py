"""Independent check of v1.0's gap filling (BodyBuilder's REPLACE4).

REPLACE4 is written here again, in numpy, from its BodyBuilder definition
(docs: ../shared/docs/MODEL_NOTES.md section 3, and the macro in the
BodyBuilder model file 2footandlegs_Mar20.txt), without looking at
src/model/replace4.c:

  for marker k of (p1, p2, p3, p4), the sub-frame
      [p(k+2), p(k+1) - p(k+2), p(k+2) - p(k+3)]   (indices mod 4)
  predicts it from its local position averaged over the frames where the
  marker and the sub-frame exist; all four predictions use the original
  markers; then marker = (marker + prediction)/2, or the prediction where
  the marker is missing, or the marker where the prediction is missing.

One fact the definition does not give: Vicon's averages leave out the
trial's last frame (found by comparing with Vicon's stored calibration,
docs/model-v1.0.md: 0.048 mm off with it, 5e-5 mm without); LAST_FRAME_OUT
follows that.

Any orthonormal frame whose first axis lies along the line and one axis
along the normal of (line, plane) gives the same predictions (the frames
differ by a constant rotation), so the exact axis order does not matter.

The check (design, see docs/robustness.md):
  A = the library's v1.0 with REPLACE4 on the RAW markers, where the
      dynamic trial has 20-frame gaps in one marker of several clusters;
  B = the library's v1.0 with REPLACE4 switched OFF (Replace4 = 0) on
      markers filled by the numpy REPLACE4 below (static and dynamic).
If the library does REPLACE4 as BodyBuilder defines it, A and B are the
same numbers up to rounding, for everything REPLACE4 feeds:
  - every static calibration point (local coordinates in technical frames);
  - the outputs built only from OFM segments: TIBA, HFTFL, FFHFA, HXFFA and
    the modeled markers of the hindfoot, forefoot and hallux;
  - ArchHeightIndex x static foot length.
Left out, on purpose: outputs using the Plug-in Gait tibia (HFTBA, FFTBA,
FETBA, ...) and the static foot length: BodyBuilder computes the PiG ankle
centre from the RAW ANK before REPLACE4 runs and the foot length from the
raw HEE, while B has to hand the library already-filled markers. The foot
length is checked against numpy directly instead.

Skipped without ../shared or the shared library (OFM_LIBRARY).
"""
import ctypes
import os
import unittest

try:
    import numpy as np
except ImportError:  # pragma: no cover - Debian's python3-numpy
    np = None

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.environ.get("OFM_SOURCE_DIR",
                        os.path.normpath(os.path.join(HERE, "..", "..")))


def shared_dir():
    d = os.environ.get("OFM_SHARED") or os.path.join(SOURCE, "..", "shared")
    return d if os.path.isdir(d) else None


def library_path():
    p = os.environ.get("OFM_LIBRARY")
    if p and os.path.exists(p):
        return p
    for b in ("build", "build-robust"):
        q = os.path.join(SOURCE, b, "libofm.so")
        if os.path.exists(q):
            return q
    return None


class Err(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("msg", ctypes.c_char * 1024)]


CLUSTERS = (("ANK", "HFB", "TUB", "SHN"),
            ("HEE", "LCA", "STL", "CPG"),
            ("P1M", "D5M", "TOE", "P5M"))

# (marker, first frame, end frame) of the dynamic trial's gaps
DYN_GAPS = (("RP1M", 110, 130), ("RSHN", 30, 50), ("LLCA", 90, 110),
            ("LP5M", 130, 150), ("RSTL", 150, 170))

LAST_FRAME_OUT = True

OFM_ONLY = ("TIBA", "HFTFL", "FFHFA", "HXFFA", "HDF0", "HDF1", "HDF2",
            "HDF3", "FOF0", "FOF1", "FOF2", "FOF3", "PROXFF", "D1M0",
            "HLX0", "HLX1", "HLX2", "HLX3")


# ---- numpy REPLACE4 ----------------------------------------------------

def _unit(v):
    n = np.linalg.norm(v, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n


def _frames(origin, line, plane):
    """Rotation matrices (n, 3, 3), columns = axes: e1 along line, e2
    normal to (line, plane), e3 = e1 x e2."""
    e1 = _unit(line)
    e2 = _unit(np.cross(line, plane))
    e3 = np.cross(e1, e2)
    return np.stack([e1, e2, e3], axis=2)


def replace4(p):
    """p: list of four (n, 3) arrays with NaN for missing; returns new
    list."""
    pred = []
    for k in range(4):
        o = p[(k + 2) % 4]
        R = _frames(o, p[(k + 1) % 4] - o, o - p[(k + 3) % 4])
        local = np.einsum("nij,ni->nj", R, p[k] - o)
        ok = np.all(np.isfinite(local), axis=1)
        if LAST_FRAME_OUT and len(ok) > 1:
            ok[-1] = False
        mean = local[ok].mean(axis=0) if ok.any() else np.full(3, np.nan)
        pred.append(o + np.einsum("nij,j->ni", R, mean))
    out = []
    for k in range(4):
        x, v = p[k], pred[k]
        xv = np.all(np.isfinite(x), axis=1)[:, None]
        vv = np.all(np.isfinite(v), axis=1)[:, None]
        out.append(np.where(xv & vv, (x + v) / 2.0, np.where(xv, x, v)))
    return out


def replace4_trial(markers):
    """All six REPLACE4 clusters of a trial {name: (n, 3)}; a copy."""
    m = dict(markers)
    for side in "LR":
        for cl in CLUSTERS:
            names = [side + n for n in cl]
            if all(n in m for n in names):
                for n, v in zip(names, replace4([m[n] for n in names])):
                    m[n] = v
    return m


# ---- the library through ctypes -----------------------------------------

class Lib:
    def __init__(self, path):
        L = ctypes.CDLL(path)
        P, S, I, D = (ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int,
                      ctypes.c_double)
        self.L = L
        sig = {
            "ofm_c3d_read": (I, [ctypes.c_char_p, ctypes.POINTER(P),
                                 ctypes.POINTER(Err)]),
            "ofm_c3d_free": (None, [P]),
            "ofm_capi_c3d_nframes": (S, [P]),
            "ofm_capi_c3d_npoints": (S, [P]),
            "ofm_capi_c3d_first_frame": (ctypes.c_long, [P]),
            "ofm_capi_c3d_point_rate": (D, [P]),
            "ofm_capi_c3d_point_label": (ctypes.c_char_p, [P, S]),
            "ofm_capi_c3d_points": (None, [P, ctypes.POINTER(D)]),
            "ofm_capi_settings_new": (P, []),
            "ofm_capi_settings_free": (None, [P]),
            "ofm_capi_settings_set_version": (None, [P, I]),
            "ofm_settings_from_c3d": (I, [P, P]),
            "ofm_settings_set": (I, [P, ctypes.c_char_p, ctypes.c_char_p,
                                     ctypes.POINTER(Err)]),
            "ofm_trial_new": (P, [S, D, ctypes.c_long]),
            "ofm_trial_add_marker": (ctypes.POINTER(D),
                                     [P, ctypes.c_char_p,
                                      ctypes.POINTER(Err)]),
            "ofm_trial_free": (None, [P]),
            "ofm_calibrate": (I, [P, P, ctypes.POINTER(P),
                                  ctypes.POINTER(Err)]),
            "ofm_calib_free": (None, [P]),
            "ofm_capi_calib_npoints": (S, [P]),
            "ofm_capi_calib_point": (I, [P, S, ctypes.POINTER(ctypes.c_char_p),
                                         ctypes.POINTER(I),
                                         ctypes.POINTER(ctypes.c_char_p),
                                         ctypes.POINTER(D)]),
            "ofm_capi_calib_foot_length": (D, [P, I]),
            "ofm_process_dynamic": (I, [P, P, P, ctypes.POINTER(P),
                                        ctypes.POINTER(Err)]),
            "ofm_outputs_free": (None, [P]),
            "ofm_capi_outputs_nframes": (S, [P]),
            "ofm_capi_outputs_nchannels": (S, [P]),
            "ofm_capi_outputs_name": (ctypes.c_char_p, [P, S]),
            "ofm_capi_outputs_data": (ctypes.POINTER(D), [P, S]),
        }
        for name, (res, args) in sig.items():
            f = getattr(L, name)  # AttributeError: library too old
            f.restype = res
            f.argtypes = args

    def read(self, path):
        """(markers {label: (n,3)}, c3d handle, n, rate, first)."""
        c = ctypes.c_void_p()
        e = Err()
        if self.L.ofm_c3d_read(path.encode(), ctypes.byref(c),
                               ctypes.byref(e)) != 0:
            raise RuntimeError(e.msg.decode())
        n = self.L.ofm_capi_c3d_nframes(c)
        npts = self.L.ofm_capi_c3d_npoints(c)
        buf = np.zeros(n * npts * 3)
        self.L.ofm_capi_c3d_points(
            c, buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        buf = buf.reshape(n, npts, 3)
        markers = {}
        for i in range(npts):
            label = self.L.ofm_capi_c3d_point_label(c, i).decode()
            label = label.rsplit(":", 1)[-1]
            if label and label not in markers:
                markers[label] = buf[:, i, :].copy()
        return (markers, c, n, self.L.ofm_capi_c3d_point_rate(c),
                self.L.ofm_capi_c3d_first_frame(c))

    def trial(self, markers, n, rate, first):
        t = self.L.ofm_trial_new(n, rate, first)
        e = Err()
        for name, xyz in markers.items():
            ptr = self.L.ofm_trial_add_marker(t, name.encode(),
                                              ctypes.byref(e))
            if not ptr:
                raise RuntimeError(e.msg.decode())
            arr = np.ctypeslib.as_array(ptr, shape=(n * 3,))
            arr[:] = np.ascontiguousarray(xyz, dtype=float).reshape(-1)
        return t

    def settings(self, c3d, replace4_off):
        s = self.L.ofm_capi_settings_new()
        self.L.ofm_settings_from_c3d(c3d, s)
        self.L.ofm_capi_settings_set_version(s, 10)
        if replace4_off:
            e = Err()
            if self.L.ofm_settings_set(s, b"Replace4", b"0",
                                       ctypes.byref(e)) != 0:
                raise RuntimeError(e.msg.decode())
        return s

    def calibrate(self, trial, settings):
        cal = ctypes.c_void_p()
        e = Err()
        if self.L.ofm_calibrate(trial, settings, ctypes.byref(cal),
                                ctypes.byref(e)) != 0:
            raise RuntimeError(e.msg.decode())
        return cal

    def calib_points(self, cal):
        out = {}
        for i in range(self.L.ofm_capi_calib_npoints(cal)):
            name, seg = ctypes.c_char_p(), ctypes.c_char_p()
            side = ctypes.c_int()
            xyz = (ctypes.c_double * 3)()
            self.L.ofm_capi_calib_point(cal, i, ctypes.byref(name),
                                        ctypes.byref(side), ctypes.byref(seg),
                                        xyz)
            out["LR"[side.value] + name.value.decode()] = np.array(xyz[:])
        return out

    def process(self, trial, cal):
        o = ctypes.c_void_p()
        e = Err()
        if self.L.ofm_process_dynamic(trial, cal, None, ctypes.byref(o),
                                      ctypes.byref(e)) != 0:
            raise RuntimeError(e.msg.decode())
        n = self.L.ofm_capi_outputs_nframes(o)
        res = {}
        for i in range(self.L.ofm_capi_outputs_nchannels(o)):
            name = self.L.ofm_capi_outputs_name(o, i).decode()
            ptr = self.L.ofm_capi_outputs_data(o, i)
            res[name] = np.ctypeslib.as_array(ptr, shape=(n * 3,)).copy() \
                .reshape(n, 3)
        self.L.ofm_outputs_free(o)
        return res


def _gapped(markers, gaps):
    m = {k: v.copy() for k, v in markers.items()}
    for name, f0, f1 in gaps:
        m[name][f0:f1] = np.nan
    return m


@unittest.skipIf(np is None, "numpy is missing")
class TestGapsReplace4(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sd, lib = shared_dir(), library_path()
        if not sd or not lib:
            raise unittest.SkipTest("needs ../shared and libofm.so")
        try:
            cls.lib = Lib(lib)
        except AttributeError as e:
            raise unittest.SkipTest("library lacks the model yet: %s" % e)
        d = os.path.join(sd, "data", "openofm", "Default")
        cls.st = cls.lib.read(os.path.join(d, "static.c3d"))
        cls.dy = cls.lib.read(os.path.join(d, "dynamic.c3d"))

    @classmethod
    def tearDownClass(cls):
        for t in (cls.st, cls.dy):
            cls.lib.L.ofm_c3d_free(t[1])

    def _run(self, smark, dmark, replace4_off):
        lib = self.lib
        s = lib.settings(self.st[1], replace4_off)
        st = lib.trial(smark, *self.st[2:])
        dy = lib.trial(dmark, *self.dy[2:])
        try:
            cal = lib.calibrate(st, s)
            try:
                pts = lib.calib_points(cal)
                fl = [lib.L.ofm_capi_calib_foot_length(cal, k)
                      for k in (0, 1)]
                out = lib.process(dy, cal)
            finally:
                lib.L.ofm_calib_free(cal)
        finally:
            lib.L.ofm_trial_free(st)
            lib.L.ofm_trial_free(dy)
            lib.L.ofm_capi_settings_free(s)
        return pts, fl, out

    def test_replace4_matches_bodybuilder_rule(self):
        smark = self.st[0]
        dmark = _gapped(self.dy[0], DYN_GAPS)
        pts_a, fl_a, out_a = self._run(smark, dmark, False)
        pts_b, fl_b, out_b = self._run(replace4_trial(smark),
                                       replace4_trial(dmark), True)
        # static calibration: every local point
        self.assertEqual(sorted(pts_a), sorted(pts_b))
        worst = max(np.max(np.abs(pts_a[k] - pts_b[k])) for k in pts_a)
        self.assertLess(worst, 1e-7, "calibration points differ by %g mm"
                        % worst)
        # static foot length: mean |HEE - TOE| with raw HEE, REPLACE4 TOE
        r4 = replace4_trial(smark)
        for k, side in enumerate("LR"):
            d = np.linalg.norm(smark[side + "HEE"] - r4[side + "TOE"], axis=1)
            self.assertAlmostEqual(fl_a[k], np.nanmean(d), delta=1e-6)
        # dynamic outputs built from OFM segments only
        compared = 0
        for name, a in out_a.items():
            base = name[1:] if name[:1] in "LR" else name
            b = out_b[name]
            if base in OFM_ONLY:
                va = np.isfinite(a)
                np.testing.assert_array_equal(va, np.isfinite(b),
                                              err_msg=name)
                if va.any():
                    self.assertLess(np.max(np.abs(a[va] - b[va])), 1e-6,
                                    name)
                    compared += 1
            elif base == "ArchHeightIndex":
                k = "LR".index(name[0])
                x, y = a[:, 2] * fl_a[k], b[:, 2] * fl_b[k]  # value in Z
                ok = np.isfinite(x)
                np.testing.assert_array_equal(ok, np.isfinite(y))
                self.assertLess(np.max(np.abs(x[ok] - y[ok])), 1e-6, name)
                compared += 1
        self.assertGreaterEqual(compared, 8, "too few channels compared")
        # and the gaps really were filled: valid inside every gap
        for marker, f0, f1 in DYN_GAPS:
            ch = out_a.get(marker[0] + "FFHFA")
            self.assertIsNotNone(ch)
            self.assertTrue(np.all(np.isfinite(ch[f0:f1])), marker)


if __name__ == "__main__":
    unittest.main()
