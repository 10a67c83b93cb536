"""openofm.validate() and `ofm validate --json` (OFM_CLI) are one
computation (the library's ofm_validate_subject): on the Default subject (a
folder of links to the shared static.c3d, dynamic.c3d,
dynamic_processed.c3d), with the stored 8 mm PiG markers, with 14 mm and
with PiG off, every number Python returns is the one the CLI prints (%.6g
of the same double), and so are the counts, the judged flags, the PiG
verdict and note, the worst component; a subject that fails gives the same
message; and so on an archive of processed trials (../shared/data/events,
Default's processed trial alone). Skipped without numpy, the shared
library, OFM_CLI or the data.
"""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

try:
    from .test_pig import DEFAULT, link_subject, np, openofm, _import_error
except ImportError:
    from test_pig import DEFAULT, link_subject, np, openofm, _import_error

CLI = os.environ.get("OFM_CLI")


def _same(test, py, cli, where):
    """py (Python's value) printed as the CLI prints it equals cli."""
    if isinstance(py, float):
        test.assertIsNotNone(cli, where)
        test.assertEqual(float("%.6g" % py), cli, where)
    elif isinstance(py, dict):
        test.assertEqual(sorted(py), sorted(cli), where)
        for k in py:
            _same(test, py[k], cli[k], where + "." + k)
    elif isinstance(py, list):
        test.assertEqual(len(py), len(cli), where)
        for i, (a, b) in enumerate(zip(py, cli)):
            _same(test, a, b, "%s[%d]" % (where, i))
    else:
        test.assertEqual(py, cli, where)


@unittest.skipIf(np is None, "numpy not installed")
@unittest.skipIf(openofm is None, "openofm not importable: %s" % (_import_error,))
@unittest.skipIf(DEFAULT is None, "shared data not found (../shared/data/openofm/Default)")
@unittest.skipIf(not CLI, "OFM_CLI not set")
class ValidateAgreesWithCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        link_subject(cls.tmp)
        # a subject whose reference has no OFM channel: the same error
        link_subject(cls.tmp, "NoChan", reference="dynamic.c3d")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def cli(self, *args):
        p = subprocess.run([CLI, "validate", self.tmp, "--json"] + list(args),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.assertEqual(p.returncode, 5, p.stderr)   # NoChan fails (nothing compared)
        return json.loads(p.stdout.decode("utf-8"))

    def agree(self, cli_args, **options):
        run = self.cli(*cli_args)
        cli = {s["name"]: s for s in run["subjects"]}
        py = openofm.validate(self.tmp, **options)
        self.assertEqual(sorted(py), sorted(cli))
        self.assertEqual(py["NoChan"], {"error": cli["NoChan"]["error"]})
        sub = py["Default"]
        self.assertIsInstance(sub, openofm.ValidateSubject)
        want = cli["Default"]
        summary = dict(sub.summary)
        worst = summary.pop("worst")
        _same(self, summary, want, "Default")
        # the run's worst and mean are its one compared subject's
        self.assertEqual(run["worst"].pop("subject"), "Default")
        _same(self, worst, run["worst"], "worst")
        _same(self, sub.summary["mean_nrmse"], run["mean_nrmse"], "mean_nrmse")
        # the plain dict: the channels' numbers, in the CLI's rows
        rows = {c["name"]: c for c in want["channels"]}
        self.assertEqual(sorted(sub), sorted(rows))
        for name, comps in sub.items():
            r = rows[name]
            self.assertEqual(comps is not None, r["computed"], name)
            self.assertEqual(sub.judged[name], r["judged"], name)
            self.assertEqual(sub.model[name], r["model"], name)
            for k, c in enumerate(comps or []):
                _same(self, {"frames": c["n"], "rmse": c["rmse"], "nrmse": c["nrmse"],
                             "range": c["range"], "max_abs": c["max_abs"]},
                      {f: r["components"][k][f] for f in ("frames", "rmse", "nrmse",
                                                          "range", "max_abs")},
                      "%s[%d]" % (name, k))
        self.assertEqual(sorted(sub.not_judged),
                         sorted(n for n, r in rows.items() if not r["judged"]))
        for reason in sub.not_judged.values():
            self.assertEqual(reason, want["pig_note"])
        return sub

    def test_stored_8mm(self):
        sub = self.agree([])
        # Vicon's PiG ran with 14 mm: the knee's rows are the diameter's,
        # shown and not judged; the pelvis (no diameter in it) is judged
        self.assertEqual(sub.summary["pig_check"], "marker diameter")
        self.assertIn("RKneeAngles", sub.not_judged)
        self.assertTrue(sub.judged["RPelvisAngles"])
        self.assertEqual(len(sub), 28)

    def test_14mm(self):
        sub = self.agree(["--pig-marker-diameter", "14"], PiGMarkerDiameter=14)
        self.assertEqual(sub.summary["pig_check"], "agrees")
        self.assertEqual(sub.not_judged, {})

    def test_pig_off(self):
        sub = self.agree(["--pig", "off"], PiG="off")
        self.assertEqual(sub.summary["pig_channels"], 0)
        self.assertEqual(len(sub), 16)

    def test_archive(self):
        # an archive (processed trials, no static): two of biomechZoo's (the
        # OFM's and PiG's outputs), BTK's (PiG's only) and gaitalytics'
        # treadmill walk (other static offsets: the foot's rows not
        # judged), then Default's processed trial alone (another marker
        # diameter): the same numbers and verdicts as the CLI's --json
        ev = os.path.normpath(os.path.join(DEFAULT, "..", "..", "events"))
        names = ["biomechZoo_HC002D06.c3d", "biomechZoo_HC030A05.c3d",
                 "BTKData_FunctionalWalk.c3d", "gaitalytics_treadmill_events.c3d"]
        if not all(os.path.isfile(os.path.join(ev, n)) for n in names):
            self.skipTest("../shared/data/events not found")
        arch = os.path.join(self.tmp, "arch")
        os.mkdir(arch)
        for n in names:
            os.symlink(os.path.join(ev, n), os.path.join(arch, n))
        unjudged = 0
        for path in (arch, os.path.join(DEFAULT, "dynamic_processed.c3d")):
            p = subprocess.run([CLI, "validate", path, "--json"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
            self.assertEqual(p.returncode, 0, p.stderr)
            cli = {t["name"]: t for t in json.loads(p.stdout.decode("utf-8"))["trials"]}
            py = openofm.validate(path)
            self.assertEqual(sorted(py), sorted(cli))
            for name, sub in py.items():
                want = cli[name]
                summary = dict(sub.summary)
                rows = summary.pop("channels")
                _same(self, summary, {k: want[k] for k in summary}, name)
                self.assertEqual([r["name"] for r in rows],
                                 [c["name"] for c in want["channels"]], name)
                for r, c in zip(rows, want["channels"]):
                    where = name + ":" + r["name"]
                    for k in ("model", "computed"):
                        self.assertEqual(r[k], c[k], where)
                    # the CLI names judged for PiG's rows (the OFM's all are)
                    self.assertEqual(r["judged"], c.get("judged", True), where)
                    self.assertEqual(sub.judged[r["name"]], r["judged"], where)
                    for a, b in zip(r["components"], c["components"]):
                        _same(self, {k: a[k] for k in ("axis", "frames", "rmse", "nrmse",
                                                       "max_abs")},
                              {k: b[k] for k in ("axis", "frames", "rmse", "nrmse",
                                                 "max_abs")}, where)
                    self.assertEqual(len(r["components"]), len(c["components"]), where)
                unjudged += len(sub.not_judged)
        self.assertGreater(unjudged, 0)   # the diameter's and the offsets' rows

    def test_refuses_as_the_cli(self):
        # PiG only (`ofm validate --pig only`: exit 2), before any subject
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.validate(self.tmp, PiG="only")
        self.assertEqual(cm.exception.code, 2)


if __name__ == "__main__":
    unittest.main()
