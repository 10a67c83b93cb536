"""openofm.events(): the events a C3D file has, and detection, against the
lab's events of sample_09 (EVENT group: Right Foot Strike at 1.11667 s is
frame 68 at 60 Hz, time 0 = frame 1) and the imposed events of the demo's
synthetic trial (ofm demo: detection within one frame of them).

Skipped without numpy, the shared library or, for sample_09, the shared
data (set OFM_SHARED or put the shared folder beside the checkout)."""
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
    except Exception:  # library missing: skip
        openofm = None


def _shared():
    env = os.environ.get("OFM_SHARED")
    if env and os.path.isdir(env):
        return env
    src = os.environ.get("OFM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    d = os.path.join(src, "..", "shared")
    return d if os.path.isdir(d) else None


SHARED = _shared()
S09 = os.path.join(SHARED, "data", "c3d", "c3d.org", "sample_09", "PlugInC3D.c3d") if SHARED else None


@unittest.skipIf(openofm is None, "openofm (numpy + libofm) not available")
class EventsTest(unittest.TestCase):
    @unittest.skipIf(not S09 or not os.path.exists(S09), "sample_09 not found")
    def test_sample09_file_events(self):
        ev = openofm.events(S09)
        self.assertEqual(len(ev), 8)
        self.assertEqual((ev[0]["context"], ev[0]["label"], ev[0]["frame"]),
                         ("Right", "Foot Strike", 68))
        self.assertAlmostEqual(ev[0]["time"], 1.11667, places=4)
        self.assertTrue(all(e["source"] == "file" for e in ev))
        self.assertEqual(sorted(e["time"] for e in ev), [e["time"] for e in ev])

    @unittest.skipIf(not S09 or not os.path.exists(S09), "sample_09 not found")
    def test_sample09_detect(self):
        lab = openofm.events(S09)
        kept = openofm.events(S09, detect=True)          # the lab's events stay
        self.assertEqual([(e["context"], e["label"], e["frame"]) for e in kept],
                         [(e["context"], e["label"], e["frame"]) for e in lab])
        det = openofm.events(S09, detect=True, replace=True)
        self.assertEqual({e["source"] for e in det}, {"force", "kinematic"})
        for e in lab:   # each lab event has a detected one within 50 ms
            best = min(abs(d["time"] - e["time"]) for d in det
                       if d["context"] == e["context"] and d["label"] == e["label"])
            self.assertLessEqual(best, 0.050)
        force = openofm.events(S09, detect=True, replace=True, method="force")
        self.assertEqual(len(force), 4)

    def test_errors(self):
        with self.assertRaises(ValueError):
            openofm.events("x.c3d", method="psychic")
        with self.assertRaises(openofm.OFMError):
            openofm.events("/nonexistent/trial.c3d")

    def test_demo_trial(self):
        cli = os.environ.get("OFM_CLI")
        if not cli:
            self.skipTest("OFM_CLI not set")
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([cli, "demo", d, "--version", "1.1"], check=True,
                           stdout=subprocess.DEVNULL)
            dyn = os.path.join(d, "dynamic.c3d")
            imposed = openofm.events(dyn)
            self.assertGreaterEqual(len(imposed), 8)
            # the imposed events are Zeni's extrema (synth.h): zeni finds them
            det = openofm.events(dyn, detect=True, replace=True, method="zeni")
            self.assertGreaterEqual(len(det), len(imposed) - 2)
            for e in det:
                best = min(abs(i["time"] - e["time"]) for i in imposed
                           if i["context"] == e["context"] and i["label"] == e["label"])
                self.assertLessEqual(best, 0.0101)   # one frame at 100 Hz

    def test_settings_markers_map(self):
        # settings= applies the file's markers: map as `ofm events --settings`
        # does (before, the binding read the labels as they are): here the
        # left heel and toe are read as other names, so the left foot falls
        # back to LANK/LHLX, as the command's events and note say
        cli = os.environ.get("OFM_CLI")
        if not cli:
            self.skipTest("OFM_CLI not set")
        import json
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([cli, "demo", d], check=True, stdout=subprocess.DEVNULL)
            dyn = os.path.join(d, "dynamic.c3d")
            yml = os.path.join(d, "map.yml")
            with open(yml, "w") as f:
                f.write("markers:\n  XHEE: LHEE\n  XTOE: LTOE\n")
            plain = openofm.events(dyn, detect=True, replace=True)
            mapped = openofm.events(dyn, detect=True, replace=True, settings=yml)
            run = subprocess.run([cli, "events", dyn, "--replace", "--json", "--settings", yml],
                                 capture_output=True, text=True, check=True)
            self.assertIn("left LANK/LHLX", run.stderr)
            key = lambda ev: [(e["context"], e["label"], e["frame"], e["source"]) for e in ev]
            self.assertEqual(key(mapped), key(json.loads(run.stdout)))
            self.assertNotEqual([e["time"] for e in mapped], [e["time"] for e in plain])
            with self.assertRaises(openofm.OFMError):
                openofm.events(dyn, settings=os.path.join(d, "none.yml"))


if __name__ == "__main__":
    unittest.main()
