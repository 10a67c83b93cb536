"""Tests of the openofm Python package (run by ctest with OFM_LIBRARY set).

Skipped without numpy, the shared library or the shared data. Expected
values come from independent sources: the C3D file's own header numbers
(205 frames from 191 at 100 Hz, documented in shared/docs/MODEL_NOTES.md),
Vicon's processed file, and the paper's v1.0 agreement (NRMSE < 0.01).
"""
import math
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
_import_error = None
if np is not None:
    try:
        import openofm
    except Exception as e:  # library missing: skip, do not fail
        _import_error = e


def _shared():
    env = os.environ.get("OFM_SHARED")
    if env and os.path.isdir(env):
        return env
    src = os.environ.get("OFM_SOURCE_DIR",
                         os.path.join(os.path.dirname(__file__), "..", ".."))
    d = os.path.join(src, "..", "shared")
    return d if os.path.isdir(os.path.join(d, "data", "openofm", "Default")) else None


SHARED = _shared()
DEFAULT = os.path.join(SHARED, "data", "openofm", "Default") if SHARED else None


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
class TestErrors(unittest.TestCase):
    def test_missing_file_raises(self):
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.read_c3d("/nonexistent/dir/x.c3d")
        self.assertIn("x.c3d", str(cm.exception))
        self.assertEqual(cm.exception.code, 3)

    def test_not_a_c3d(self):
        d = tempfile.mkdtemp()
        try:
            p = os.path.join(d, "bad.c3d")
            with open(p, "wb") as f:
                f.write(b"hello")
            with self.assertRaises(openofm.OFMError) as cm:
                openofm.read_c3d(p)
            self.assertEqual(cm.exception.code, 4)
        finally:
            shutil.rmtree(d)

    def test_validate_refuses_v11(self):
        # as `ofm validate --version 1.1` (exit 2): Vicon's plug-in is v1.0;
        # refused before the folder is looked at
        for v in ("1.1", 1.1):
            with self.assertRaises(openofm.OFMError) as cm:
                openofm.validate("/tmp/val", version=v)
            self.assertEqual(cm.exception.code, 2)
            self.assertIn("v1.0", str(cm.exception))

    def test_validate_missing_folder(self):
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.validate("/nonexistent/dir/nope")
        self.assertEqual(cm.exception.code, 3)
        self.assertIn("/nonexistent/dir/nope", str(cm.exception))
        d = tempfile.mkdtemp()
        try:
            f = os.path.join(d, "file.txt")
            open(f, "w").close()
            with self.assertRaises(openofm.OFMError) as cm:
                openofm.validate(f)
            self.assertEqual(cm.exception.code, 3)
            with self.assertRaises(openofm.OFMError) as cm:
                openofm.validate(d)          # a folder without subjects
            self.assertEqual(cm.exception.code, 3)
        finally:
            shutil.rmtree(d)

    @unittest.skipIf(DEFAULT is None, "shared data not found (set OFM_SHARED)")
    def test_validate_never_vacuous(self):
        # as `ofm validate`: a subject lacking its reference, a dangling link
        # and a reference without OFM channels are errors, never skipped
        d = tempfile.mkdtemp()
        try:
            for sub in ("NoRef", "NoChan"):
                os.mkdir(os.path.join(d, sub))
                for n in ("static.c3d", "dynamic.c3d"):
                    shutil.copy(os.path.join(DEFAULT, n), os.path.join(d, sub, n))
            shutil.copy(os.path.join(DEFAULT, "dynamic.c3d"),
                        os.path.join(d, "NoChan", "dynamic_processed.c3d"))
            os.symlink(os.path.join(d, "nowhere"), os.path.join(d, "Gone"))
            os.mkdir(os.path.join(d, "plots"))   # no trial: not a subject
            rep = openofm.validate(d)
            self.assertEqual(sorted(rep), ["Gone", "NoChan", "NoRef"])
            self.assertIn("dynamic_processed.c3d: missing", rep["NoRef"]["error"])
            self.assertIn("dangling link", rep["Gone"]["error"])
            self.assertIn("no OFM channel", rep["NoChan"]["error"])
        finally:
            shutil.rmtree(d)

    def test_rmse_known_values(self):
        a = np.zeros((4, 3))
        b = np.zeros((4, 3))
        a[:, 0] = [1, 1, 1, 1]          # constant error 1 -> rmse 1
        b[:, 0] = [0, 2, 4, 8]          # reference range 8 -> nrmse 1/8
        a[:, 0] += b[:, 0]
        a[2, 1] = np.nan                # NaN frame ignored
        b[:, 1] = [0, 1, 2, 3]
        a[:, 1] = [3, 4, np.nan, 6]     # error 3 in 3 frames
        r = openofm.rmse(a, 10, b, 10)
        self.assertAlmostEqual(r[0]["rmse"], 1.0)
        self.assertAlmostEqual(r[0]["nrmse"], 1.0 / 8.0)
        self.assertEqual(r[1]["n"], 3)
        self.assertAlmostEqual(r[1]["rmse"], 3.0)
        self.assertAlmostEqual(r[1]["range"], 3.0)   # reference over frames 0,1,3
        self.assertTrue(math.isnan(r[2]["nrmse"]))   # flat reference

    def test_rmse_alignment_by_first_frame(self):
        b = np.arange(30, dtype=float).reshape(10, 3)   # frames 5..14
        a = b[3:8].copy()                               # frames 8..12
        r = openofm.rmse(a, 8, b, 5)
        self.assertEqual(r[0]["n"], 5)
        self.assertEqual(r[0]["rmse"], 0.0)
        r = openofm.rmse(a, 9, b, 5)                    # off by one frame
        self.assertAlmostEqual(r[0]["rmse"], 3.0)


SAMPLE01 = os.path.join(SHARED, "data", "c3d", "c3d.org", "sample_01") if SHARED else None


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
@unittest.skipIf(SAMPLE01 is None or not os.path.isdir(SAMPLE01 or ""), "c3d.org samples not found")
class TestSample01(unittest.TestCase):
    """c3d.org sample_01: the same data in six encodings (its readme)."""

    def test_six_variants_identical(self):
        base = openofm.read_c3d(os.path.join(SAMPLE01, "Eb015pr.c3d"))
        self.assertEqual(base.points.shape, (450, 26, 3))
        self.assertEqual(base.rate, 50.0)
        self.assertEqual(base.analog.shape, (450 * 4, 16))
        self.assertEqual(base.analog_rate, 200.0)
        self.assertEqual(base.analog_labels[:3], ["FX1", "FY1", "FZ1"])
        self.assertEqual(base.parameters["ANALOG"]["USED"], 16)
        for name in ("Eb015pi", "Eb015si", "Eb015sr", "Eb015vi", "Eb015vr"):
            c = openofm.read_c3d(os.path.join(SAMPLE01, name + ".c3d"))
            self.assertEqual(c.labels, base.labels, name)
            np.testing.assert_array_equal(np.isnan(c.points), np.isnan(base.points), name)
            # integer files hold multiples of POINT:SCALE (0.0833 here)
            np.testing.assert_allclose(c.points, base.points, atol=0.05, equal_nan=True,
                                       err_msg=name)
            np.testing.assert_allclose(c.analog, base.analog, atol=1e-3, err_msg=name)


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
@unittest.skipIf(DEFAULT is None, "shared data not found")
class TestDefault(unittest.TestCase):
    def test_read_c3d(self):
        c = openofm.read_c3d(os.path.join(DEFAULT, "dynamic.c3d"))
        self.assertEqual(c.points.shape[0], 205)
        self.assertEqual(c.first_frame, 191)
        self.assertEqual(c.rate, 100.0)
        self.assertEqual(c.points.shape, (205, len(c.labels), 3))
        self.assertIn("RHEE", [l.split(":")[-1] for l in c.labels])
        self.assertEqual(c.parameters["POINT"]["UNITS"], "mm")
        # MODEL_NOTES: MarkerDiameter 8 in the PROCESSING group
        md = c.parameters["PROCESSING"]["MarkerDiameter"]
        self.assertAlmostEqual(float(np.ravel(md)[0]), 8.0)
        self.assertEqual(c.residuals.shape, (205, len(c.labels)))
        # invalid samples are NaN exactly where the residual is negative
        self.assertTrue(np.array_equal(np.isnan(c.points[:, :, 0]), c.residuals < 0))

    def test_vicon_channels_and_nan(self):
        c = openofm.read_c3d(os.path.join(DEFAULT, "dynamic_processed.c3d"))
        labels = [l.split(":")[-1] for l in c.labels]
        for ch in ("RHFTBA", "LHFTBA", "RTIBA", "LHXFFA"):
            self.assertIn(ch, labels)
        self.assertIn("LHipAngles", c.parameters["POINT"]["ANGLES"])

    def test_static_dynamic_vs_vicon(self):
        cal = openofm.static(os.path.join(DEFAULT, "static.c3d"), version="1.0")
        self.assertEqual(cal.version, "1.0")
        self.assertEqual(cal.side_present, {"L": True, "R": True})
        # foot length = |HEE - TOE| is a human foot: 150..350 mm
        for side in "LR":
            self.assertGreater(cal.foot_length[side], 150)
            self.assertLess(cal.foot_length[side], 350)
        out, info = openofm.dynamic(os.path.join(DEFAULT, "dynamic.c3d"), cal, with_info=True)
        self.assertEqual(info["first_frame"], 191)
        vicon = openofm.read_c3d(os.path.join(DEFAULT, "dynamic_processed.c3d"))
        labels = [l.split(":")[-1] for l in vicon.labels]
        for ch in ("RHFTBA", "LFFHFA", "RTIBA", "LHXFFA"):
            self.assertEqual(out[ch].shape, (205, 3))
            ref = vicon.points[:, labels.index(ch), :]
            for comp in openofm.rmse(out[ch], 191, ref, vicon.first_frame):
                # paper: v1.0 agrees with Vicon to NRMSE < 0.0083
                self.assertLess(comp["nrmse"], 0.01, ch)

    def test_process_equals_static_then_dynamic(self):
        s, d = os.path.join(DEFAULT, "static.c3d"), os.path.join(DEFAULT, "dynamic.c3d")
        a = openofm.process(s, d, version="1.0")
        b = openofm.dynamic(d, openofm.static(s, version="1.0"))
        self.assertEqual(sorted(a), sorted(b))
        np.testing.assert_array_equal(a["RFFTBA"], b["RFFTBA"])

    def test_dynamic_to_files(self):
        s, d = os.path.join(DEFAULT, "static.c3d"), os.path.join(DEFAULT, "dynamic.c3d")
        cal = openofm.static(s, version="1.0")
        ref = openofm.dynamic(d, cal)
        tmp = tempfile.mkdtemp()
        try:
            oc, ov = os.path.join(tmp, "walk.c3d"), os.path.join(tmp, "walk.csv")
            self.assertEqual(openofm.dynamic_to_files(d, cal, c3d=oc, csv=ov), "")
            # the C3D: the walking trial plus our channels, float32 of dynamic()'s
            c = openofm.read_c3d(oc)
            labels = [l.split(":")[-1] for l in c.labels]
            for ch in ("RHFTBA", "LFFHFA", "RTIBA", "LHXFFA", "RFOF1", "LArchHeightIndex"):
                got = c.points[:, labels.index(ch), :]
                np.testing.assert_allclose(got, ref[ch].astype(np.float32), rtol=0,
                                           atol=1e-4, equal_nan=True, err_msg=ch)
            self.assertIn("RHFTBA", c.parameters["POINT"]["ANGLES"])
            # the CSV: one row per frame, the same values to 9 digits
            with open(ov) as f:
                head = f.readline().strip().split(",")
            rows = np.genfromtxt(ov, delimiter=",", skip_header=1)
            self.assertEqual(rows.shape[0], 205)
            np.testing.assert_array_equal(rows[:, 0], np.arange(191, 191 + 205))
            col = head.index("RFFTBA_X")
            np.testing.assert_allclose(rows[:, col:col + 3], ref["RFFTBA"], rtol=1e-8,
                                       atol=1e-9, equal_nan=True)
            # the input is never an output
            with self.assertRaises(openofm.OFMError) as cm:
                openofm.dynamic_to_files(d, cal, csv=d)
            self.assertEqual(cm.exception.code, 2)
            with self.assertRaises(ValueError):
                openofm.dynamic_to_files(d, cal)
        finally:
            shutil.rmtree(tmp)

    def test_options_change_results(self):
        s, d = os.path.join(DEFAULT, "static.c3d"), os.path.join(DEFAULT, "dynamic.c3d")
        flat = openofm.process(s, d, RHindFootFlat=True)
        base = openofm.process(s, d, RHindFootFlat=False)
        # hindfoot flat moves HFplantar: the right hindfoot angles change,
        # the left ones (other side's option) do not
        self.assertGreater(np.nanmax(np.abs(flat["RHFTBA"] - base["RHFTBA"])), 0.01)
        np.testing.assert_allclose(flat["LHFTBA"], base["LHFTBA"], atol=1e-9)

    def test_version_11_against_openofm_reference(self):
        # the openOFM Python's own v1.1 output on this trial (shared data);
        # TIBA is left out: that code takes each TIBA angle as an arcsine
        # (MODEL_NOTES section 6), so it is not a reference for it
        out, info = openofm.process(os.path.join(DEFAULT, "static.c3d"),
                                    os.path.join(DEFAULT, "dynamic.c3d"),
                                    version="1.1", with_info=True)
        self.assertEqual(info["version"], "1.1")
        ref = np.genfromtxt(os.path.join(DEFAULT, "reference-openofm-python-v1.1.csv"),
                            delimiter=",", names=True)
        self.assertEqual(list(ref["frame"][:1]), [info["first_frame"]])
        for side in "LR":
            for base in ("HFTBA", "FFTBA", "FFHFA", "HXFFA"):
                for k, axis in enumerate("XYZ"):
                    col = "%s%s_%s" % (side, base, axis)
                    np.testing.assert_allclose(out[side + base][:, k], ref[col], atol=1e-4,
                                               err_msg=col)
            # paper: the v1.1 hallux has no coronal rotation
            self.assertLess(np.nanmax(np.abs(out[side + "HXFFA"][:, 2])), 1e-9)

    def test_settings_file_and_precedence(self):
        s, d = os.path.join(DEFAULT, "static.c3d"), os.path.join(DEFAULT, "dynamic.c3d")
        tmp = tempfile.mkdtemp()
        try:
            yml = os.path.join(tmp, "settings.yml")
            with open(yml, "w") as f:
                f.write("processing:\n  RHindFootFlat: True\n")
            from_file = openofm.process(s, d, settings=yml)
            from_option = openofm.process(s, d, RHindFootFlat=True)
            base = openofm.process(s, d, RHindFootFlat=False)
            np.testing.assert_array_equal(from_file["RHFTBA"], from_option["RHFTBA"])
            # a keyword option wins over the file
            overridden = openofm.process(s, d, settings=yml, RHindFootFlat=False)
            np.testing.assert_array_equal(overridden["RHFTBA"], base["RHFTBA"])
            self.assertGreater(np.nanmax(np.abs(from_file["RHFTBA"] - base["RHFTBA"])), 0.01)
            with open(yml, "w") as f:
                f.write("processing:\n  - not a mapping\n")
            with self.assertRaises(openofm.OFMError):
                openofm.static(s, settings=yml)
        finally:
            shutil.rmtree(tmp)

    def test_calibration_save_load(self):
        cal = openofm.static(os.path.join(DEFAULT, "static.c3d"))
        tmp = tempfile.mkdtemp()
        try:
            path = os.path.join(tmp, "calib.txt")
            cal.save(path)
            back = openofm.Calibration.load(path)
            self.assertEqual(back.version, cal.version)
            self.assertEqual(back.foot_length, cal.foot_length)
            self.assertEqual(back.points, cal.points)
            d = os.path.join(DEFAULT, "dynamic.c3d")
            np.testing.assert_array_equal(openofm.dynamic(d, back)["LFFHFA"],
                                          openofm.dynamic(d, cal)["LFFHFA"])
        finally:
            shutil.rmtree(tmp)

    def test_calibration_load_vicon_c3d(self):
        # Vicon's static_processed.c3d holds its calibration (%RD1M0X ...):
        # loaded, it reproduces Vicon's own dynamic output
        cal = openofm.Calibration.load(os.path.join(DEFAULT, "static_processed.c3d"))
        self.assertEqual(cal.version, "1.0")
        self.assertEqual(cal.side_present, {"L": True, "R": True})
        self.assertGreater(len(cal.points), 0)
        out = openofm.dynamic(os.path.join(DEFAULT, "dynamic.c3d"), cal)
        vicon = openofm.read_c3d(os.path.join(DEFAULT, "dynamic_processed.c3d"))
        labels = [l.split(":")[-1] for l in vicon.labels]
        for ch in ("RHFTBA", "LFFHFA", "RTIBA", "LHXFFA"):
            ref = vicon.points[:, labels.index(ch), :]
            for comp in openofm.rmse(out[ch], 191, ref, vicon.first_frame):
                self.assertEqual(comp["n"], 205)
                self.assertLess(comp["nrmse"], 0.01, ch)

    @unittest.skipUnless(os.access(os.environ.get("OFM_CLI", ""), os.X_OK),
                         "OFM_CLI (the ofm program) not given")
    def test_calibration_load_ofm_static_c3d(self):
        # `ofm static --c3d` stores the calibration it also writes as text:
        # both load to the same calibration (float32 in the C3D)
        tmp = tempfile.mkdtemp()
        try:
            txt, c3d = os.path.join(tmp, "s.calib"), os.path.join(tmp, "s.c3d")
            subprocess.run([os.environ["OFM_CLI"], "static", os.path.join(DEFAULT, "static.c3d"),
                            "-o", txt, "--c3d", c3d], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            a, b = openofm.Calibration.load(txt), openofm.Calibration.load(c3d)
            self.assertEqual(b.version, a.version)
            self.assertEqual(b.side_present, a.side_present)
            for side in "LR":
                self.assertAlmostEqual(b.foot_length[side], a.foot_length[side], delta=1e-3)
            pa = {(p["side"], p["name"]): p["xyz"] for p in a.points}
            pb = {(p["side"], p["name"]): p["xyz"] for p in b.points}
            self.assertEqual(sorted(pa), sorted(pb))
            for k in pa:
                np.testing.assert_allclose(pb[k], pa[k], atol=1e-3, err_msg=str(k))
            # a C3D holding no calibration: the library's message (code 5)
            plain = os.path.join(SHARED, "data", "c3d", "c3d.org", "sample_01", "Eb015pr.c3d")
            if os.path.isfile(plain):
                with self.assertRaises(openofm.OFMError) as cm:
                    openofm.Calibration.load(plain)
                self.assertEqual(cm.exception.code, 5)
                self.assertIn("Eb015pr.c3d: no calibration", str(cm.exception))
        finally:
            shutil.rmtree(tmp)

    def _no_right_heel(self, tmp, name):
        """A copy of Default/<name>.c3d whose RHEE label is RHEX (its one
        occurrence: the POINT:LABELS entry), so the right foot lacks RHEE."""
        with open(os.path.join(DEFAULT, name + ".c3d"), "rb") as f:
            data = f.read()
        self.assertEqual(data.count(b"RHEE"), 1)
        path = os.path.join(tmp, name + ".c3d")
        with open(path, "wb") as f:
            f.write(data.replace(b"RHEE", b"RHEX"))
        return path

    def _ofm_warnings(self, fn, *args, **kw):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = fn(*args, **kw)
        return result, [str(w.message) for w in caught
                        if issubclass(w.category, openofm.OFMWarning)]

    def test_skipped_foot_warns(self):
        s, d = os.path.join(DEFAULT, "static.c3d"), os.path.join(DEFAULT, "dynamic.c3d")
        tmp = tempfile.mkdtemp()
        try:
            s1, d1 = self._no_right_heel(tmp, "static"), self._no_right_heel(tmp, "dynamic")
            full, got = self._ofm_warnings(openofm.process, s, d)
            self.assertEqual(got, [])                    # complete trials: silent
            cal, got = self._ofm_warnings(openofm.static, s)
            self.assertEqual((got, cal.warning), ([], ""))
            # static lacking RHEE: left foot only, said once
            cal1, got = self._ofm_warnings(openofm.static, s1)
            self.assertEqual(got, [s1 + ": static trial: right foot skipped, it lacks RHEE"])
            self.assertEqual(cal1.side_present, {"L": True, "R": False})
            self.assertIn("right foot skipped", cal1.warning)
            # walking trial lacking RHEE, full calibration
            out, got = self._ofm_warnings(openofm.dynamic, d1, cal, with_info=True)
            out, info = out
            self.assertEqual(got, [d1 + ": walking trial: right foot skipped, it lacks RHEE"])
            self.assertEqual(info["warning"], "walking trial: right foot skipped, it lacks RHEE")
            self.assertNotIn("RHFTBA", out)
            np.testing.assert_allclose(out["LHFTBA"], full["LHFTBA"], atol=1e-9)
            # process(): the static's warning, then the walking trial's
            out, got = self._ofm_warnings(openofm.process, s1, d)
            self.assertEqual(len(got), 2)
            self.assertIn("static trial: right foot skipped, it lacks RHEE", got[0])
            self.assertIn("walking trial: right foot skipped", got[1])
            self.assertNotIn("RHFTBA", out)
            # a warning, not an error: it can be made one by the caller
            with warnings.catch_warnings():
                warnings.simplefilter("error", openofm.OFMWarning)
                with self.assertRaises(openofm.OFMWarning):
                    openofm.dynamic(d1, cal)
        finally:
            shutil.rmtree(tmp)

    def test_unknown_option_raises(self):
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.static(os.path.join(DEFAULT, "static.c3d"), NoSuchOption=1)
        self.assertIn("NoSuchOption", str(cm.exception))

    def test_validate(self):
        d = tempfile.mkdtemp()
        try:
            os.symlink(DEFAULT, os.path.join(d, "Default"))
            rep = openofm.validate(d)
            self.assertEqual(list(rep), ["Default"])
            chans = rep["Default"]
            for ch in ("RTIBA", "LTIBA", "RHFTBA", "LHFTBA", "RFFTBA", "LFFTBA",
                       "RFFHFA", "LFFHFA", "RHXFFA", "LHXFFA"):
                self.assertIn(ch, chans)
                for comp in chans[ch]:
                    self.assertEqual(comp["n"], 205)
                    self.assertLess(comp["nrmse"], 0.01)
            self.assertEqual(len(chans["RArchHeightIndex"]), 1)
            # version="1.0" (the only one Vicon's plug-in has) is accepted
            again = openofm.validate(d, version="1.0")
            self.assertEqual(again["Default"]["RHFTBA"], chans["RHFTBA"])
        finally:
            shutil.rmtree(d)


if __name__ == "__main__":
    unittest.main()
