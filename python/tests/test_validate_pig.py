"""openofm.validate() covers Plug-in Gait's angles (run by ctest with
OFM_LIBRARY): on the Default subject (a folder of links to the shared
static.c3d, dynamic.c3d, dynamic_processed.c3d) the 12 PiG channels come
beside the OFM's 16, in the same shape; with PiG's 14 mm markers (as Vicon
ran it) they are Vicon's to float level (tests/cli_validate.sh holds the
same levels: 3e-5 deg on the angles, 1e-4 on AbsAnkleAngle); the stored
8 mm leaves the knee degrees off; PiG="off" returns the OFM's alone.
Skipped without numpy, the shared library or the shared data.
"""
import shutil
import tempfile
import unittest

# numpy, the package and the shared Default subject, or None (the skips);
# a package's module under ctest, a top-level one under the install stage's
# "unittest discover -t python/tests"
try:
    from .test_pig import DEFAULT, link_subject, np, openofm, _import_error
except ImportError:
    from test_pig import DEFAULT, link_subject, np, openofm, _import_error

PIG = ["PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles", "FootProgressAngles",
       "AbsAnkleAngle"]


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % (_import_error,))
@unittest.skipIf(DEFAULT is None, "shared data not found (../shared/data/openofm/Default)")
class ValidatePiG(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        link_subject(cls.tmp)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def pig_rows(self, rep):
        return {k: v for k, v in rep.items() if k[1:] in PIG}

    def test_channels_and_levels_14mm(self):
        rep = openofm.validate(self.tmp, PiGMarkerDiameter=14)["Default"]
        pig = self.pig_rows(rep)
        self.assertEqual(sorted(pig), sorted(s + c for c in PIG for s in "LR"))
        self.assertEqual(len(rep), 28)
        for name, comps in pig.items():
            self.assertIsNotNone(comps, name)
            self.assertEqual(len(comps), 1 if "AbsAnkle" in name else 3, name)
            for k in comps:
                self.assertEqual(set(k), {"n", "rmse", "range", "nrmse", "max_abs"})
                self.assertEqual(k["n"], 205, name)
        ang = max(k["max_abs"] for n, c in pig.items() if "AbsAnkle" not in n for k in c)
        absa = max(k["max_abs"] for n, c in pig.items() if "AbsAnkle" in n for k in c)
        self.assertLess(ang, 3e-5)
        self.assertLess(absa, 1e-4)

    def test_stored_8mm_off_and_pig_off(self):
        rep = openofm.validate(self.tmp)["Default"]
        knee = max(k["max_abs"] for k in rep["RKneeAngles"])
        pelvis = max(k["max_abs"] for k in rep["RPelvisAngles"])
        self.assertGreater(knee, 0.1)     # the diameter's effect (about 0.8 deg)
        self.assertLess(pelvis, 1e-4)     # no diameter in the pelvis
        off = openofm.validate(self.tmp, PiG="off")["Default"]
        self.assertEqual(self.pig_rows(off), {})
        self.assertEqual(len(off), 16)
        for name in off:   # the OFM's rows are those of the PiG run
            self.assertEqual(off[name], rep[name], name)


if __name__ == "__main__":
    unittest.main()
