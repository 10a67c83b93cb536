"""Plug-in Gait through the Python package (run by ctest with OFM_LIBRARY).

openofm.process() with PiG="on" returns Vicon's PiG channels beside the
OFM's; on the Default pair (PiG's 14 mm markers, as Vicon ran it) they are
Vicon's own (dynamic_processed.c3d, read by read_c3d) to 1e-4 deg and
1e-3 mm, the targets of tests/test_pig_vicon.c; PiG="off" returns none
and the OFM channels unchanged.
Skipped without numpy, the shared library or the shared data.
"""
import os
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


def _default():
    env = os.environ.get("OFM_SHARED")
    src = os.environ.get("OFM_SOURCE_DIR",
                         os.path.join(os.path.dirname(__file__), "..", ".."))
    for d in ([env] if env else []) + [os.path.join(src, "..", "shared")]:
        p = os.path.join(d, "data", "openofm", "Default")
        if os.path.isdir(p):
            return p
    return None


DEFAULT = _default()


def link_subject(folder, name="Default", reference="dynamic_processed.c3d"):
    """folder/name made a subject folder of links to the shared Default's
    static.c3d, dynamic.c3d and, as dynamic_processed.c3d, its file
    reference."""
    d = os.path.join(folder, name)
    os.mkdir(d)
    for n, src in (("static.c3d", "static.c3d"), ("dynamic.c3d", "dynamic.c3d"),
                   ("dynamic_processed.c3d", reference)):
        os.symlink(os.path.abspath(os.path.join(DEFAULT, src)), os.path.join(d, n))
ANGLES = ["PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles", "FootProgressAngles"]


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
@unittest.skipIf(DEFAULT is None, "shared data not found (set OFM_SHARED)")
class TestPig(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        st = os.path.join(DEFAULT, "static.c3d")
        dy = os.path.join(DEFAULT, "dynamic.c3d")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cls.on = openofm.process(st, dy, PiG="on", PiGMarkerDiameter=14)
            cls.off = openofm.process(st, dy, PiG="off")
        cls.vicon = openofm.read_c3d(os.path.join(DEFAULT, "dynamic_processed.c3d"))

    def test_angles_are_vicons(self):
        labels = self.vicon.labels
        worst = 0.0
        for side in "LR":
            for a in ANGLES:
                name = side + a
                self.assertIn(name, self.on)
                ref = self.vicon.points[:, labels.index(name), :]
                ours = self.on[name]
                self.assertEqual(ours.shape, ref.shape)
                # validity exact, values to 1e-4 deg
                np.testing.assert_array_equal(np.isnan(ours), np.isnan(ref))
                ok = ~np.isnan(ref)
                worst = max(worst, float(np.max(np.abs(ours[ok] - ref[ok]))))
        self.assertLess(worst, 1e-4)

    def test_joint_centres_are_vicons(self):
        labels = self.vicon.labels
        worst = 0.0
        for side in "LR":
            for bone in ("FEP", "FEO", "TIO"):  # HJC, KJC, AJC
                name = side + bone
                ref = self.vicon.points[:, labels.index(name), :]
                ours = self.on[name]
                ok = ~np.isnan(ref[:, 0])
                worst = max(worst, float(np.max(np.abs(ours[ok] - ref[ok]))))
        self.assertLess(worst, 1e-3)

    def test_trial_alone_is_vicons(self):
        # calib=None with PiG="only": Plug-in Gait from the values the trial
        # stores (before, a Calibration was required: no binding could do
        # what `ofm dynamic TRIAL --pig only` does); Vicon's angles to 1e-4
        dy = os.path.join(DEFAULT, "dynamic.c3d")
        alone = openofm.dynamic(dy, None, PiG="only", PiGMarkerDiameter=14)
        self.assertFalse(any(k.endswith("HFTBA") for k in alone))  # no OFM
        labels = self.vicon.labels
        worst = 0.0
        for side in "LR":
            for a in ANGLES:
                ref = self.vicon.points[:, labels.index(side + a), :]
                ours = alone[side + a]
                np.testing.assert_array_equal(np.isnan(ours), np.isnan(ref))
                ok = ~np.isnan(ref)
                worst = max(worst, float(np.max(np.abs(ours[ok] - ref[ok]))))
        self.assertLess(worst, 1e-4)
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "alone.c3d")
            self.assertEqual(openofm.dynamic_to_files(dy, None, c3d=out, PiG="only"), "")
            self.assertIn("LKneeAngles", openofm.read_c3d(out).labels)
        # no calibration is refused for anything else, as the CLI's
        # `ofm dynamic` without --calib is
        with self.assertRaises(TypeError):
            openofm.dynamic(dy, None)
        with self.assertRaises(TypeError):
            openofm.dynamic(dy, None, PiG="on")

    @unittest.skipIf(not os.environ.get("OFM_CLI"), "OFM_CLI (the ofm command) not set")
    def test_settings_reach_the_walking_trial(self):
        # process(settings=) reads the walking trial with the settings too,
        # as `ofm process --settings` does: its markers: map gives the walk
        # (relabelled here by `ofm events -o --settings`) its LASI and RTHI
        # back. Before, only the static was read with it: "the trial lacks
        # the pelvis markers"
        with tempfile.TemporaryDirectory() as d:
            rev, fwd = os.path.join(d, "rev.yml"), os.path.join(d, "map.yml")
            with open(rev, "w") as f:
                f.write("markers:\n  Hueft_L: LASI\n  Oberschenkel_R: RTHI\n")
            with open(fwd, "w") as f:
                f.write("markers:\n  LASI: Hueft_L\n  RTHI: Oberschenkel_R\n")
            walk = os.path.join(d, "walk.c3d")
            subprocess.run([os.environ["OFM_CLI"], "events", os.path.join(DEFAULT, "dynamic.c3d"),
                            "-o", walk, "--settings", rev], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            self.assertNotIn("LASI", openofm.read_c3d(walk).labels)
            st = os.path.join(DEFAULT, "static.c3d")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                mapped = openofm.process(st, walk, settings=fwd, PiG="on", PiGMarkerDiameter=14)
                cal = openofm.static(st, settings=fwd, PiG="on", PiGMarkerDiameter=14)
                alone = openofm.dynamic(walk, cal, settings=fwd, PiG="on")
            for k, v in self.on.items():
                np.testing.assert_array_equal(mapped[k], v, err_msg=k)
                np.testing.assert_array_equal(alone[k], v, err_msg=k)

    def test_off_has_no_pig_and_same_ofm(self):
        self.assertFalse(any(k.endswith("KneeAngles") for k in self.off))
        for k, v in self.off.items():
            np.testing.assert_array_equal(self.on[k], v, err_msg=k)


if __name__ == "__main__":
    unittest.main()
