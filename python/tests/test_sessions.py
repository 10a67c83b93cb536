"""openofm.sessions(): the sessions and walking trials of a folder tree, the
same as `ofm batch -n` lists them (both are the library's
ofm_sessions_scan), on a tree of empty files built here (discovery reads no
trial).

Skipped without the package (numpy, the shared library); the comparison
with the command also needs the command (OFM_CLI, set by ctest)."""
import os
import subprocess
import tempfile
import unittest

try:
    import openofm
except Exception:  # numpy or the library missing: skip
    openofm = None

FILES = ["a/Static01.c3d", "a/walk1.c3d", "a/walk2.C3D", "a/walk1.ofm.c3d",
         "a/walk1_processed.c3d", "a/sub/static.c3d", "a/sub/w.c3d",
         "b/static_1.c3d", "b/static_2.c3d", "b/walk.c3d", "c/walk.c3d"]


@unittest.skipIf(openofm is None, "openofm (numpy + libofm) not available")
class SessionsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = os.path.join(self.tmp.name, "lab")
        for f in FILES:
            p = os.path.join(self.root, *f.split("/"))
            os.makedirs(os.path.dirname(p), exist_ok=True)
            open(p, "wb").close()

    def tearDown(self):
        self.tmp.cleanup()

    def test_tree(self):
        r = openofm.sessions(self.root)
        rel = [s["relative"] for s in r["sessions"]]
        self.assertEqual(rel, ["a", "a/sub", "b"])
        a, sub, b = r["sessions"]
        self.assertTrue(a["static"].endswith("Static01.c3d"))
        self.assertIsNone(a["error"])
        walking = {os.path.basename(t["path"]): t for t in a["trials"]}
        self.assertEqual(sorted(walking), ["walk1.c3d", "walk2.C3D"])
        self.assertTrue(all(t["state"] == "todo" for t in walking.values()))
        self.assertTrue(walking["walk1.c3d"]["output"].endswith("walk1.ofm.c3d"))
        self.assertEqual(len(sub["trials"]), 1)
        self.assertIsNone(b["static"])
        self.assertIn("2 files match", b["error"])
        self.assertEqual([t["state"] for t in b["trials"]], ["fail"])
        other = {os.path.basename(t["path"]): t for t in r["other"]}
        self.assertEqual(other["walk1.ofm.c3d"]["state"], "skip")
        self.assertIn("already processed", other["walk1_processed.c3d"]["reason"])
        self.assertIn("no static trial", other["walk.c3d"]["reason"])

    def test_pattern_and_out(self):
        out = os.path.join(self.tmp.name, "out")
        r = openofm.sessions(self.root, static_pattern="*01*", out=out)
        self.assertEqual([s["relative"] for s in r["sessions"]], ["a"])
        t = [t for t in r["sessions"][0]["trials"] if t["path"].endswith("walk1.c3d")][0]
        self.assertEqual(os.path.normpath(t["output"]),
                         os.path.normpath(os.path.join(out, "a", "walk1.ofm.c3d")))

    def test_static_optional(self):
        # as `ofm batch --pig only -n`: the folder without a static (c) is a
        # session of its trial, its static "" and no error
        r = openofm.sessions(self.root, static_optional=True)
        self.assertEqual([s["relative"] for s in r["sessions"]], ["a", "a/sub", "b", "c"])
        c = r["sessions"][3]
        self.assertEqual(c["static"], "")
        self.assertIsNone(c["error"])
        self.assertEqual([(os.path.basename(t["path"]), t["state"]) for t in c["trials"]],
                         [("walk.c3d", "todo")])
        self.assertIsNone(r["sessions"][2]["static"])  # the failed one stays failed

    @unittest.skipIf(not os.environ.get("OFM_CLI"), "OFM_CLI (the ofm command) not set")
    def test_static_optional_as_pig_only_dry_run(self):
        run = subprocess.run([os.environ["OFM_CLI"], "batch", self.root, "-n", "--pig", "only"],
                             capture_output=True, text=True)
        r = openofm.sessions(self.root, static_optional=True)
        c = r["sessions"][3]
        want = ["session " + c["folder"],
                "  static  none (--pig only: each trial's own stored values)",
                "  walking %s -> %s" % (c["trials"][0]["path"], c["trials"][0]["output"])]
        lines = run.stdout.splitlines()
        at = lines.index(want[0])
        self.assertEqual(lines[at:at + 3], want)

    def test_missing_root(self):
        with self.assertRaises(openofm.OFMError) as cm:
            openofm.sessions(os.path.join(self.tmp.name, "none"))
        self.assertEqual(cm.exception.code, 3)
        self.assertIn("none", str(cm.exception))

    @unittest.skipIf(not os.environ.get("OFM_CLI"), "OFM_CLI (the ofm command) not set")
    def test_same_as_batch_dry_run(self):
        run = subprocess.run([os.environ["OFM_CLI"], "batch", self.root, "-n"],
                             capture_output=True, text=True)
        self.assertEqual(run.returncode, 1)  # the plan holds a failed session
        lines = run.stdout.splitlines()
        r = openofm.sessions(self.root)
        planned = []
        for s in r["sessions"]:
            if s["error"]:
                planned += ["session " + s["folder"], "  FAILED  " + s["error"]]
                continue
            planned += ["session " + s["folder"], "  static  " + s["static"]]
            planned += ["  walking %s -> %s" % (t["path"], t["output"])
                        for t in s["trials"] if t["state"] == "todo"]
        self.assertEqual(lines[:len(planned)], planned)
        listed = [ln for ln in lines[len(planned):] if not ln.startswith("ofm batch:")]
        ours = ["%s %s: %s" % ("fail   " if t["state"] == "fail" else "skip   ",
                               t["path"], t["reason"])
                for t in sum((s["trials"] for s in r["sessions"]), []) + r["other"]
                if t["state"] != "todo" and not t["path"].endswith(".ofm.c3d")]
        self.assertEqual(sorted(listed), sorted(ours))


if __name__ == "__main__":
    unittest.main()
