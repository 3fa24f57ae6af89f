"""What `mader run` prints at the end of a run: the starved warning (from report.json, through
report.load) and the replay page's failures, which never change the exit status."""
import contextlib
import io
import json
import os
import tempfile
import unittest

from mader_launch import run
from mader_launch.__main__ import build_parser


def finished_run(out):
    r = run.Run(build_parser().parse_args(["run", "--out", out]))
    r.rate = "0.5"
    return r


class RunEndTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.out = self.tmp.name
        self.run = finished_run(self.out)

    def report(self, text):
        with open(os.path.join(self.out, "report.json"), "w") as f:
            f.write(text)

    def printed(self, method):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            method()
        return out.getvalue(), err.getvalue()

    def test_the_starved_warning(self):
        self.report(json.dumps({"starved": True, "starved_reason": "median CPU share 0.36 < 0.50"}))
        out, _ = self.printed(self.run.starved_warning)
        self.assertEqual(
            out,
            f"swap: WARNING: the agents were starved of CPU at rate 0.5 on {run.nproc()} cores "
            "(median CPU share 0.36 < 0.50).\n"
            "swap: WARNING: their compute figures, over-budget plans and deadlines are the "
            "machine's, not the planner's; a lower --rate gives each agent more CPU per "
            "simulated second.\n",
        )

    def test_no_warning_when_not_starved_or_no_report(self):
        self.assertEqual(self.printed(self.run.starved_warning), ("", ""))
        for text in ('{"starved": false}', '{"starved": "true"}', '{"broken', "[1]"):
            self.report(text)
            self.assertEqual(self.printed(self.run.starved_warning), ("", ""), text)

    def test_no_replay_page_without_a_run_log(self):
        out, err = self.printed(self.run.replay_page)
        self.assertEqual(out, "")
        self.assertEqual(err, f"swap: no replay page: the monitor wrote no {self.out}/run.jsonl\n")


if __name__ == "__main__":
    unittest.main()
