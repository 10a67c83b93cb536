"""Plug-in Gait kinetics through the Python package: openofm.dynamic on a
shared Vicon walk with force plates returns L/R Ankle/Knee/Hip Force,
Moment, Power and the ground reaction channels, equal to Vicon's own in
the file (the C test test_kinetics_process holds every channel of 13
trials; here the binding's path); Kinetics="off" returns none; a bad
ForcePlates raises with the usage code. Skipped without numpy, the shared
library or the shared data."""

import os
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
    except Exception as e:  # pragma: no cover
        _import_error = e


def _shared():
    env = os.environ.get("OFM_SHARED")
    if env and os.path.isdir(env):
        return env
    src = os.environ.get("OFM_SOURCE_DIR",
                         os.path.join(os.path.dirname(__file__), "..", ".."))
    d = os.path.join(src, "..", "shared")
    return d if os.path.isdir(d) else None


SHARED = _shared()
TRIAL = (os.path.join(SHARED, "data", "events", "biomechZoo_HC002D06.c3d")
         if SHARED else None)
KINETIC = ["%s%s%s" % (s, j, q) for s in "LR" for j in ("Ankle", "Knee", "Hip")
           for q in ("Force", "Moment", "Power")]
GROUND = ["%s%s" % (s, g) for s in "LR"
          for g in ("GroundReactionForce", "GroundReactionMoment", "NormalisedGRF")]


@unittest.skipIf(openofm is None, "openofm not importable: %s" % _import_error)
@unittest.skipIf(TRIAL is None or not os.path.exists(TRIAL or ""),
                 "shared data not found (set OFM_SHARED)")
class TestKinetics(unittest.TestCase):
    def setUp(self):
        self.cal = openofm.Calibration.load(TRIAL)
        # the trial's OFM is the older plug-in's: said as a warning
        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", openofm.OFMWarning)

    def tearDown(self):
        self._w.__exit__(None, None, None)

    def test_channels_equal_vicon(self):
        out = openofm.dynamic(TRIAL, self.cal, PiG="on")
        vicon = openofm.read_c3d(TRIAL)
        tol = {"Force": 3e-6, "Moment": 2e-3, "Power": 4e-6,
               "GroundReactionForce": 2e-6, "GroundReactionMoment": 1.5e-3,
               "NormalisedGRF": 2.5e-5}
        for name in KINETIC + GROUND:
            self.assertIn(name, out)
            ours, theirs = out[name], vicon.point(name)
            valid = ~np.isnan(ours[:, 0])
            np.testing.assert_array_equal(valid, ~np.isnan(theirs[:, 0]), name)
            self.assertGreater(valid.sum(), 50, name)
            key = next(k for k in ("GroundReactionForce", "GroundReactionMoment",
                                   "NormalisedGRF") if k in name) \
                if "Ground" in name or "Normalised" in name else \
                next(q for q in ("Force", "Moment", "Power") if name.endswith(q))
            err = np.max(np.abs(ours[valid] - theirs[valid]))
            self.assertLessEqual(err, tol[key], name)

    def test_off_gives_none(self):
        out = openofm.dynamic(TRIAL, self.cal, PiG="on", Kinetics="off")
        for name in KINETIC + GROUND:
            self.assertNotIn(name, out)
        self.assertIn("LHipAngles", out)

    def test_process_passes_kinetics(self):
        # process(): Kinetics and ForcePlates reach the walking trial, as
        # `ofm process --kinetics`, `--plates` (the static is the same walk)
        on = openofm.process(TRIAL, TRIAL, PiG="only")
        self.assertIn("LAnkleMoment", on)
        off = openofm.process(TRIAL, TRIAL, PiG="only", Kinetics="off")
        for name in KINETIC + GROUND:
            self.assertNotIn(name, off)
        self.assertIn("LHipAngles", off)
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.process(TRIAL, TRIAL, PiG="only", ForcePlates="L=3")
        self.assertEqual(cm.exception.code, 2)

    def test_bad_plates(self):
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.dynamic(TRIAL, self.cal, PiG="on", ForcePlates="L=3")
        self.assertEqual(cm.exception.code, 2)
        self.assertIn("plate 3", str(cm.exception))


if __name__ == "__main__":
    unittest.main()
