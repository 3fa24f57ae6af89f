"""The resume rule (a run is done iff report.json and a run.json recording exactly its flags now),
and a whole sweep through the command with a stand-in for swap.sh: what runs, what is kept,
what is run again, and the exit codes and messages of bad usage."""
import contextlib
import io
import json
import os
import shutil
import tempfile
import textwrap
import unittest
from unittest import mock

from mader_launch import sweep
from mader_launch.__main__ import build_parser


def sweep_main(argv):
    """`mader sweep ...` through the launcher's parser."""
    args = build_parser().parse_args(argv)
    return args.func(args)


class RuleTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.record = {"program": "swap", "args": ["--seed", "1"]}

    def tearDown(self):
        shutil.rmtree(self.dir)

    def put(self, name, text):
        with open(os.path.join(self.dir, name), "w") as f:
            f.write(text)

    def test_rule(self):
        self.assertFalse(sweep.is_done(self.dir, self.record))  # nothing
        self.put("report.json", "{}")
        self.assertFalse(sweep.is_done(self.dir, self.record))  # interrupted: no run.json
        sweep.mark_done(self.dir, self.record, {"exit": 0})
        self.assertTrue(sweep.is_done(self.dir, self.record))
        # A changed cell runs again.
        self.assertFalse(sweep.is_done(self.dir, {"program": "swap", "args": ["--seed", "2"]}))
        self.assertFalse(sweep.is_done(self.dir, {"program": "swap", "args": ["--seed", "1"],
                                                  "tree": "/other"}))
        os.remove(os.path.join(self.dir, "report.json"))
        self.assertFalse(sweep.is_done(self.dir, self.record))  # no report
        self.put("report.json", "{}")
        self.put("run.json", "{not json")
        self.assertFalse(sweep.is_done(self.dir, self.record))


class InterruptTest(unittest.TestCase):
    def test_interrupt_stops_the_child(self):
        """Ctrl-C during a run: the child is stopped (by its PID) and the interrupt goes on."""
        import signal
        import subprocess
        import threading
        d = tempfile.mkdtemp()
        try:
            pid_file = os.path.join(d, "pid")
            cmd = ["bash", "-c", f"echo $$ > {pid_file}; exec sleep 30"]
            threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
            with self.assertRaises(KeyboardInterrupt):
                sweep._run_child(cmd, os.path.join(d, "log"), cwd=d)
            with open(pid_file) as f:
                pid = int(f.read())
            with self.assertRaises(ProcessLookupError):
                os.kill(pid, 0)  # gone (and reaped)
            self.assertIsNone(sweep._child)
        finally:
            shutil.rmtree(d)


# A stand-in for swap.sh: writes a report whose figures are its flags' --seed, or fails as the
# environment says; counts its runs in CALLS.
FAKE_SWAP = textwrap.dedent("""\
    import json, os, sys
    args = sys.argv[1:]
    out = args[args.index("--out") + 1]
    with open(os.environ["CALLS"], "a") as f:
        f.write(" ".join(args) + "\\n")
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 0
    if os.environ.get("FAIL_SEED") == str(seed):
        sys.exit(1)
    if os.environ.get("STOP_SEED") == str(seed):
        json.dump({"end_reason": "interrupted"}, open(os.path.join(out, "report.json"), "w"))
        sys.exit(130)
    rep = {"swarm": {"all_reached": True, "completion_time": 10.0 + seed, "total_distance": 80,
                     "total_stops": seed, "collision_free_percent": 100.0},
           "safety": {"collision_events": 0, "min": {"ratio": 1.0 + seed / 10}},
           "agents": [{"id": 0, "reached": True, "arrival_time": 10.0 + seed}],
           "end_reason": "all_at_goal", "rate": 1}
    json.dump(rep, open(os.path.join(out, "report.json"), "w"))
    print("end: all_at_goal")
""")

SWEEP = """\
sweep: tiny
title: Tiny
runs: 2
columns: faults
cells:
  - {name: a, args: "--agents 2 --seed {run}"}
  - {name: b, args: "--agents 2 --seed {seed} --mode robust"}
"""


class SweepCommandTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.file = os.path.join(self.dir, "tiny.yaml")
        with open(self.file, "w") as f:
            f.write(SWEEP)
        self.fake = os.path.join(self.dir, "fake_swap.py")
        with open(self.fake, "w") as f:
            f.write(FAKE_SWAP)
        self.calls = os.path.join(self.dir, "calls")
        os.environ["CALLS"] = self.calls
        self.out = os.path.join(self.dir, "out")
        self.results = os.path.join(self.dir, "results")

    def tearDown(self):
        for k in ("CALLS", "FAIL_SEED", "STOP_SEED"):
            os.environ.pop(k, None)
        shutil.rmtree(self.dir)

    def fake_launch(self, args, out_dir, log_path, tree=None):
        return sweep._run_child(["python3", self.fake, *args, "--out", out_dir], log_path,
                                cwd=self.dir)

    def mader(self, *argv):
        err = io.StringIO()
        with mock.patch.object(sweep, "launch_run", self.fake_launch), \
                contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()) as out:
            try:
                rc = sweep_main(["sweep", *argv])
            except SystemExit as e:
                rc = e.code
        return rc, out.getvalue(), err.getvalue()

    def sweep(self, *extra):
        return self.mader(self.file, "--out", self.out, "--results", self.results, "--no-build",
                          *extra)

    def calls_made(self):
        if not os.path.exists(self.calls):
            return []
        with open(self.calls) as f:
            lines = f.read().splitlines()
        os.remove(self.calls)
        return lines

    def test_resume(self):
        rc, _, err = self.sweep()
        self.assertEqual(rc, 0, err)
        self.assertEqual(len(self.calls_made()), 4)
        with open(os.path.join(self.out, "a", "run2", "run.json")) as f:
            self.assertEqual(json.load(f)["record"],
                             {"program": "swap", "args": ["--agents", "2", "--seed", "2"]})
        # Again: everything is done, nothing runs.
        rc, _, err = self.sweep()
        self.assertEqual((rc, self.calls_made()), (0, []), err)
        self.assertIn("4 runs done before, 0 to run", err)
        # A larger --runs adds runs; --only runs only that cell.
        rc, _, err = self.sweep("--runs", "3", "--only", "b")
        self.assertEqual(self.calls_made(), [f"--agents 2 --seed 3 --mode robust --out "
                                             f"{self.out}/b/run3"])
        # Another --seed changes b's flags ({seed}) but not a's ({run}): b runs again.
        rc, _, err = self.sweep("--seed", "5")
        self.assertEqual(sorted(c.split(" --out ")[1] for c in self.calls_made()),
                         [f"{self.out}/b/run1", f"{self.out}/b/run2"])
        # A changed cell runs again, the other is kept.
        with open(self.file, "w") as f:
            f.write(SWEEP.replace("--mode robust", "--mode mader"))
        rc, _, err = self.sweep("--seed", "5")
        self.assertEqual(len(self.calls_made()), 2)

    def test_interrupted_and_failed_runs_are_run_again(self):
        os.environ["STOP_SEED"] = "2"
        os.environ["FAIL_SEED"] = "1"
        rc, _, err = self.sweep("--only", "a")
        self.assertEqual(rc, 1, err)
        self.assertIn("a run 1: FAILED, no report", err)
        self.assertIn("a run 2: stopped", err)
        self.assertFalse(os.path.exists(os.path.join(self.out, "a", "run2", "run.json")))
        self.calls_made()
        del os.environ["STOP_SEED"], os.environ["FAIL_SEED"]
        rc, _, err = self.sweep("--only", "a")
        self.assertEqual((rc, len(self.calls_made())), (0, 2), err)

    def test_results_page(self):
        self.sweep()
        with open(os.path.join(self.results, "tiny.json")) as f:
            js = json.load(f)
        rows = js["tables"][0]["rows"]
        self.assertEqual([r["cell"] for r in rows], ["a", "b"])
        # Cell a: seeds 1 and 2, travel times 11 and 12, stops 1 and 2, min ratio 1.1.
        self.assertAlmostEqual(rows[0]["mean travel time s"], 11.5)
        self.assertAlmostEqual(rows[0]["stops/run"], 1.5)
        self.assertAlmostEqual(rows[0]["min safety ratio"], 1.1)
        self.assertEqual(rows[0]["runs"], {"runs": 2, "without_report": 0})
        self.assertIn("launcher/mader sweep", js["command"])
        self.assertIn("--out " + self.out, js["command"])
        self.assertEqual(len(js["commit"]), 40)
        self.assertIn(js["dirty"], (True, False))
        with open(os.path.join(self.results, "tiny.md")) as f:
            md = f.read()
        self.assertIn("| a | 2 | 2 | 100.0 | 2 | 11.50 | 1.50 | 0.0 | 0.0 | 0.0 | 0 | 1.100 |", md)
        self.assertIn(js["commit"], md)
        self.assertIn(f"--seed 1 --out {self.out} --only b   # swap: --agents 2 --seed {{seed}} "
                      "--mode robust", md)
        self.assertIn(f"tiny.yaml --out {self.out} --only a   # swap: --agents 2 --seed {{run}}", md)
        # A run not done (its report gone) is counted apart.
        os.remove(os.path.join(self.out, "a", "run2", "report.json"))
        rc, _, _ = self.mader(self.file, "--out", self.out, "--results", self.results,
                              "--list")
        self.assertEqual(rc, 0)
        with mock.patch.object(sweep, "execute", lambda *a: 0):
            self.sweep()
        with open(os.path.join(self.results, "tiny.md")) as f:
            self.assertIn("| a | 1 (+1 without report) |", f.read())

    def test_usage(self):
        for argv, needle in [((self.file, "--runs", "0"), "--runs must be an integer >= 1"),
                             ((self.file, "--runs", "x"), "--runs must be"),
                             ((self.file, "--seed", "-1"), "--seed must be"),
                             ((self.file, "--only", "zz"), "no cell 'zz' in tiny"),
                             (("/nonexistent.yaml",), "/nonexistent.yaml"),
                             ((self.file, "--other", "/x"), "--other: tiny runs in one checkout"),
                             (("compare",), "--other DIR is required"),
                             ((self.file, "--frobnicate"), "unrecognized arguments")]:
            rc, _, err = self.mader(*argv)
            self.assertEqual(rc, 2, argv)
            self.assertIn(needle, err, argv)
            self.assertEqual(len(err.strip().splitlines()[-1:]), 1)
        self.assertFalse(os.path.exists(self.out))
        rc, out, _ = self.mader("--help")
        self.assertEqual(rc, 0)
        rc, out, _ = self.mader(self.file, "--list")
        self.assertEqual((rc, out.splitlines()[0]), (0, "a: --agents 2 --seed {run}"))


if __name__ == "__main__":
    unittest.main()
