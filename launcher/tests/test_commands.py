"""The small commands: credentials (made once, then left alone), plots and bench (their command
lines)."""
import contextlib
import io
import os
import shutil
import subprocess
import tempfile
import unittest
from unittest import mock

from mader_launch import credentials, plots
from mader_launch.__main__ import build_parser


def mader(*argv):
    """(exit code, parsed args or None, stderr) of `mader ARGV` parsed by these commands."""
    parser = build_parser()
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            return 0, parser.parse_args(list(argv)), err.getvalue()
        except SystemExit as e:
            return e.code, None, err.getvalue()


class ArgsTest(unittest.TestCase):
    def test_bad_usage_exits_2(self):
        for argv, needle in (
            (("credentials", "D"), "--agents"),
            (("credentials", "D", "--agents", "x"), "an integer is required"),
            (("credentials", "D", "--agents", "2", "--extra", "Bad"), "lower-case"),
            (("plots",), "one of the arguments"),
            (("plots", "OUT", "--faults", "D"), "not allowed with"),
            (("tsan", "a", "b"), "unrecognized"),
        ):
            with self.subTest(argv=argv):
                code, _, err = mader(*argv)
                self.assertEqual(code, 2)
                self.assertIn(needle, err)

    def test_help_exits_0(self):
        for argv in (("credentials", "--help"), ("plots", "--help"), ("tsan", "--help")):
            self.assertEqual(mader(*argv)[0], 0)

    def test_every_bench_argument_is_mader_bench_s(self):
        code, args, _ = mader("bench", "--problems", "100", "--help")
        self.assertEqual((code, args.bench_args), (0, ["--problems", "100", "--help"]))

    def test_plots_on_a_missing_folder(self):
        with contextlib.redirect_stderr(io.StringIO()) as err:
            self.assertEqual(plots.draw("run", "/nonexistent/run"), 1)
        self.assertIn("is not a folder", err.getvalue())


@unittest.skipUnless(shutil.which("openssl"), "openssl is not installed")
class CredentialsTest(unittest.TestCase):
    def test_made_once_and_valid(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(credentials.make(d, 2, ["extra_one"]), 0)
            names = ["agent0", "agent1", "obstacles", "monitor", "goal", "hostile", "extra_one"]
            for n in names:
                for f in ("cert.pem", "key.pem", "permissions.p7s"):
                    self.assertTrue(os.path.getsize(os.path.join(d, n, f)) > 0, (n, f))
                self.assertEqual(os.stat(os.path.join(d, n, "key.pem")).st_mode & 0o777, 0o600)
            self.assertFalse(os.path.exists(os.path.join(d, "agent2")))
            cert = os.path.join(d, "agent1", "cert.pem")
            r = subprocess.run(
                ["openssl", "verify", "-CAfile", os.path.join(d, "ca.pem"), cert],
                capture_output=True,
                text=True,
            )
            self.assertEqual(r.returncode, 0, r.stderr)
            subject = subprocess.run(
                ["openssl", "x509", "-in", cert, "-noout", "-subject"],
                capture_output=True,
                text=True,
            ).stdout
            self.assertIn("CN = agent1", subject)
            with open(os.path.join(d, "agent1", "permissions.xml")) as f:
                self.assertIn("<partitions><partition>agent1</partition></partitions>", f.read())
            with open(os.path.join(d, "governance.xml")) as f:
                self.assertIn("<data_protection_kind>ENCRYPT</data_protection_kind>", f.read())
            before = {n: os.stat(os.path.join(d, n, "cert.pem")).st_mtime_ns for n in names}
            self.assertEqual(credentials.make(d, 2, ["extra_one"]), 0)
            after = {n: os.stat(os.path.join(d, n, "cert.pem")).st_mtime_ns for n in names}
            self.assertEqual(before, after)
            self.assertEqual([f for f in os.listdir(d) if f.endswith(".tmp")], [])

    @mock.patch.dict(os.environ, {"MADER_DATA_PROTECTION": "NONE"})
    def test_a_bad_protection(self):
        with tempfile.TemporaryDirectory() as d, contextlib.redirect_stderr(io.StringIO()) as err:
            self.assertEqual(credentials.make(d, 1), 2)
        self.assertIn("SIGN or ENCRYPT", err.getvalue())


if __name__ == "__main__":
    unittest.main()
