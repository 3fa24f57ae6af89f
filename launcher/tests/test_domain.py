"""The DDS domain lock: two holders get different domains; with every domain held, none."""
import os
import subprocess
import tempfile
import unittest
from unittest import mock

from mader_launch import domain
from mader_launch.domain import Domain, DomainError


class DomainTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.folder = self.dir.name

    def tearDown(self):
        self.dir.cleanup()

    def test_two_holders_get_different_domains(self):
        a = Domain(start=5, folder=self.folder)
        b = Domain(start=5, folder=self.folder)
        self.assertEqual(a.domain, 15)
        self.assertEqual(b.domain, 16)
        a.release()
        c = Domain(start=5, folder=self.folder)
        self.assertEqual(c.domain, 15)
        b.release()
        c.release()

    def test_a_holder_in_another_process(self):
        # flock(1) as the scripts take it: the same lock as fcntl.flock.
        holder = subprocess.Popen(
            ["flock", "-n", os.path.join(self.folder, "20.lock"), "sleep", "30"]
        )
        try:
            for _ in range(100):
                if os.path.exists(os.path.join(self.folder, "20.lock")):
                    break
                subprocess.run(["sleep", "0.05"])
            subprocess.run(["sleep", "0.2"])
            d = Domain(start=10, folder=self.folder)
            self.assertEqual(d.domain, 21)
            d.release()
        finally:
            holder.kill()
            holder.wait()

    def test_the_range_wraps(self):
        d = Domain(start=219, folder=self.folder)
        e = Domain(start=219, folder=self.folder)
        self.assertEqual((d.domain, e.domain), (229, 10))

    def test_none_when_every_domain_is_held(self):
        held = [Domain(start=0, folder=self.folder) for _ in range(domain.COUNT)]
        self.assertEqual(sorted(h.domain for h in held), list(range(10, 230)))
        with self.assertRaisesRegex(DomainError, "every DDS domain"):
            Domain(start=0, folder=self.folder)
        for h in held:
            h.release()

    def test_the_folder_from_the_environment(self):
        with mock.patch.dict(os.environ, {"MADER_DOMAIN_LOCKS": self.folder}):
            self.assertEqual(domain.lock_dir(), self.folder)
        with mock.patch.dict(os.environ, {"TMPDIR": self.folder}):
            os.environ.pop("MADER_DOMAIN_LOCKS", None)
            self.assertEqual(domain.lock_dir(), os.path.join(self.folder, "mader-dds-domains"))


if __name__ == "__main__":
    unittest.main()
