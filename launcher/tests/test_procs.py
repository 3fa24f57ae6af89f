"""The processes of a run: every one stopped (TERM, then KILL), and the timed wait on the
monitor."""
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

from mader_launch import procs


def pid_alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


class ProcsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_stop_all_terms_then_kills(self):
        group = procs.Procs()
        polite = group.start(["sleep", "30"])
        ready = os.path.join(self.dir, "ready")
        stubborn = group.start(
            [
                sys.executable,
                "-c",
                "import signal, sys, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); "
                "open(sys.argv[1], 'w').close(); time.sleep(30)",
                ready,
            ]
        )
        for _ in range(200):  # until TERM is ignored
            if os.path.exists(ready):
                break
            time.sleep(0.05)
        t0 = time.monotonic()
        group.stop_all()
        took = time.monotonic() - t0
        self.assertEqual(polite.returncode, -signal.SIGTERM)
        self.assertEqual(stubborn.returncode, -signal.SIGKILL)
        self.assertGreater(took, procs.STOP_GRACE_S - 0.2)
        self.assertLess(took, procs.STOP_GRACE_S + 1.5)
        self.assertFalse(pid_alive(polite.pid) or pid_alive(stubborn.pid))
        self.assertEqual(group.started, [])

    def test_stop_all_is_quick_when_everything_stops(self):
        group = procs.Procs()
        group.start(["sleep", "30"])
        done = group.start(["true"])
        done.wait()
        t0 = time.monotonic()
        group.stop_all()
        self.assertLess(time.monotonic() - t0, 1.0)

    def test_wait_until_the_time(self):
        p = subprocess.Popen(["sleep", "30"])
        try:
            t = time.time() + 0.3
            self.assertTrue(procs.wait_until(p, t))
            self.assertGreaterEqual(time.time(), t)
            self.assertLess(time.time(), t + 0.1)
        finally:
            p.kill()
            p.wait()

    def test_wait_until_ends_with_the_process(self):
        p = subprocess.Popen(["sleep", "0.2"])
        t0 = time.time()
        self.assertFalse(procs.wait_until(p, t0 + 10))
        self.assertLess(time.time() - t0, 1.0)
        p.wait()
        self.assertFalse(procs.wait_until(p, time.time() + 10))

    def test_stderr_appended(self):
        path = os.path.join(self.dir, "err")
        group = procs.Procs()
        group.start(["sh", "-c", "echo one >&2"], stderr=path).wait()
        group.start(["sh", "-c", "echo two >&2"], stderr="+" + path).wait()
        with open(path) as f:
            self.assertEqual(f.read(), "one\ntwo\n")


if __name__ == "__main__":
    unittest.main()
