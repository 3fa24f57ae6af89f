"""`mader run`'s command line: --help exits 0, bad usage exits 2 with the reason, --print-rate and
--print-domain (nothing is started, no build needed)."""
import contextlib
import io
import os
import tempfile
import unittest
from unittest import mock

from mader_launch.__main__ import build_parser


def mader_run(*argv):
    """(exit code, stdout, stderr) of `mader run ARGV`."""
    parser = build_parser()  # the launcher's own, with its commands' parser class
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            args = parser.parse_args(["run", *argv])
            code = args.func(args)
        except SystemExit as e:
            code = e.code
    return code, out.getvalue(), err.getvalue()


class RunArgsTest(unittest.TestCase):
    def setUp(self):
        self.locks = tempfile.TemporaryDirectory()
        env = mock.patch.dict(os.environ, {"MADER_DOMAIN_LOCKS": self.locks.name})
        env.start()
        self.addCleanup(env.stop)
        self.addCleanup(self.locks.cleanup)

    def test_help(self):
        code, out, _ = mader_run("--help")
        self.assertEqual(code, 0)
        for flag in (
            "--scenario",
            "--netns",
            "--kill",
            "--print-rate",
            "--hostile-auth",
            "--dump-cap",
        ):
            self.assertIn(flag, out)

    def test_bad_usage_exits_2_with_the_reason(self):
        cases = [
            (("--agents", "4", "--radius", "4"), "--out DIR is required"),
            (
                ("--print-rate", "--agents", "4", "--rate", "0"),
                "--rate must be a number in (0, 100]",
            ),
            (("--print-rate", "--agents", "4", "--rate", "abc"), "--rate must be"),
            (("--print-rate", "--agents", "4", "--rate", "101"), "--rate must be"),
            (
                ("--print-rate", "--agents", "4", "--cores", "0"),
                "--cores must be a positive integer",
            ),
            (("--print-rate", "--agents", "4", "--cores", "x"), "--cores must be"),
            (("--print-rate", "--agents", "4", "--mode", "fast"), "--mode must be mader or robust"),
            (
                ("--print-rate", "--agents", "4", "--loss", "-0.1"),
                "'-0.1' is not a non-negative number",
            ),
            (
                ("--print-rate", "--agents", "4", "--delta-dc-ms", "x"),
                "'x' is not a non-negative number",
            ),
            (
                ("--print-rate", "--agents", "4", "--fault-seed", "1.5"),
                "--fault-seed must be an integer",
            ),
            (("--print-rate", "--agents", "4", "--kill", "1@x"), "'1@x': expected ID@T"),
            (("--print-rate", "--agents", "4", "--restart", "1"), "'1': expected ID@T"),
            (("--print-rate", "--agents", "4", "--clock-offset-ms", "1:5"), "expected ID=MS"),
            (("--print-rate",), "--print-rate needs --agents N"),
            (("--print-rate", "--agents", "x"), "--print-rate needs --agents N"),
        ]
        for argv, reason in cases:
            with self.subTest(argv=argv):
                code, out, err = mader_run(*argv)
                self.assertEqual(code, 2)
                self.assertEqual(out, "")
                self.assertEqual(err.count("\n"), 1, err)
                self.assertIn(reason, err)

    def test_an_unknown_flag_exits_2(self):
        code, _, err = mader_run("--agent", "4")
        self.assertEqual(code, 2)
        self.assertIn("--agent", err)

    def test_print_rate(self):
        self.assertEqual(
            mader_run(
                "--print-rate",
                "--cores",
                "2",
                "--agents",
                "12",
                "--radius",
                "4",
                "--obstacles",
                "3",
            )[:2],
            (
                0,
                "rate 0.25 (default rule: 12 agents among 3 dynamic obstacles on 2 cores: "
                "agents x rate <= 2 per core)\n",
            ),
        )
        self.assertEqual(
            mader_run("--print-rate", "--agents", "12", "--rate", "0.3")[:2],
            (0, "rate 0.3 (given by --rate)\n"),
        )
        # Static pillars do not count.
        self.assertEqual(
            mader_run("--print-rate", "--cores", "2", "--agents", "8", "--static", "20")[1],
            "rate 1 (default rule: 8 agents on 2 cores: agents x rate <= 4 per core)\n",
        )

    def test_print_domain_takes_a_free_one(self):
        code, out, _ = mader_run("--print-domain")
        self.assertEqual(code, 0)
        self.assertTrue(10 <= int(out) <= 229)

    def test_print_domain_with_every_domain_held(self):
        from mader_launch.domain import COUNT, Domain

        held = [Domain(start=0) for _ in range(COUNT)]
        try:
            code, out, err = mader_run("--print-domain")
        finally:
            for h in held:
                h.release()
        self.assertEqual((code, out), (2, ""))
        self.assertIn("every DDS domain in [10, 229] is taken", err)


if __name__ == "__main__":
    unittest.main()
