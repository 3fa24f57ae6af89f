"""The run's scenario: from the flags, the copy with the run's seed, the counts of the summary."""
import os
import tempfile
import unittest

from mader_launch import scenario
from mader_launch.scenario import ScenarioError


class ScenarioTest(unittest.TestCase):
    def test_from_flags(self):
        self.assertEqual(
            scenario.from_flags("circle", "4", "4", "3", "", "0", "0"),
            "name: circle4\nseed: 3\nformation: {type: circle, agents: 4, radius: 4, z: 1}\n",
        )
        self.assertEqual(
            scenario.from_flags("square", "8", "5", "1", "60", "2", "0"),
            "name: square8\nseed: 1\ntimeout: 60\n"
            "formation: {type: square, agents: 8, radius: 5, z: 1}\n"
            "obstacles:\n  random: {dynamic: 2, pillars: 0, radius: 5}\n",
        )

    def test_with_seed_replaces_the_seed(self):
        text = "name: demo\nseed: 4\nformation: {type: circle}\n  seed: 9\n"
        self.assertEqual(
            scenario.with_seed(text, 7, "x", "/src"),
            "name: demo\nseed: 7\nformation: {type: circle}\n  seed: 9\n",
        )

    def test_with_seed_adds_seed_and_name_and_makes_octomap_absolute(self):
        text = "formation: {type: circle}\nobstacles:\n  octomap: map.bt\n  other: \"/abs.bt\"\n"
        self.assertEqual(
            scenario.with_seed(text, 3, "w", "/src/dir"),
            "formation: {type: circle}\nobstacles:\n  octomap: /src/dir/map.bt\n"
            "  other: \"/abs.bt\"\nseed: 3\nname: w\n",
        )
        self.assertEqual(
            scenario.with_seed('  octomap: "m.bt"\n', 1, "w", "/d").splitlines()[0],
            '  octomap: "/d/m.bt"',
        )
        self.assertEqual(
            scenario.with_seed("  octomap: /abs/m.bt\n", 1, "w", "/d").splitlines()[0],
            "  octomap: /abs/m.bt",
        )

    def test_the_seed_bounds(self):
        self.assertEqual(scenario.check_seed("4294967295"), 4294967295)
        self.assertEqual(scenario.check_seed("007"), 7)
        for bad in ("x", "-1", "4294967296", "1.5", "", "12345678901"):
            with self.subTest(bad=bad), self.assertRaisesRegex(ScenarioError, "seed must be"):
                scenario.check_seed(bad)

    def test_seeded_copy(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "w.yaml")
            with open(src, "w") as f:
                f.write("formation: {type: circle, agents: 2, radius: 3, z: 1}\n")
            dst = os.path.join(d, "copy.yaml")
            scenario.seeded_copy(src, "5", dst)
            with open(dst) as f:
                self.assertEqual(
                    f.read(),
                    "formation: {type: circle, agents: 2, radius: 3, z: 1}\n" "seed: 5\nname: w\n",
                )
            self.assertEqual([x for x in os.listdir(d) if "tmp" in x], [])
            with self.assertRaisesRegex(ScenarioError, "would overwrite"):
                scenario.seeded_copy(src, "5", src)
            with self.assertRaisesRegex(ScenarioError, "no scenario file"):
                scenario.seeded_copy(os.path.join(d, "none.yaml"), "5", dst)

    def test_counts(self):
        self.assertEqual(
            scenario.counts("demo: 8 agents, 4 dynamic obstacles, 4 static, timeout 90 s"), (8, 4)
        )
        self.assertEqual(
            scenario.counts("c: 4 agents, 0 dynamic obstacles, 0 static, timeout 60 s"), (4, 0)
        )
        self.assertIsNone(scenario.counts("something else"))

    def test_seed_of(self):
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write("name: a\n  seed: 3\nseed: 11\nseed: 12\n")
        try:
            self.assertEqual(scenario.seed_of(f.name), "11")
        finally:
            os.remove(f.name)


if __name__ == "__main__":
    unittest.main()


def _scenario_bin():
    from mader_launch import paths

    path = paths.program("mader-scenario")
    return path if os.access(path, os.X_OK) else None


@unittest.skipUnless(_scenario_bin(), "mader-scenario is not built ($MADER_BUILD_DIR)")
class SeededWorldTest(unittest.TestCase):
    """The copy read by mader-scenario: the seed, the original's agents and name, and the seed's
    own random obstacles (the copy with the original's seed has the original's); an invalid copy
    is refused and nothing is left behind."""

    def setUp(self):
        from mader_launch import paths

        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.demo = os.path.join(paths.SCENARIOS, "demo.yaml")

    def tearDown(self):
        self.tmp.cleanup()

    def tool(self, flag, path):
        import subprocess

        return subprocess.run(
            [_scenario_bin(), flag, path], capture_output=True, text=True, check=True
        ).stdout

    def copy(self, seed):
        dst = os.path.join(self.dir, f"demo{seed}.yaml")
        scenario.seeded_copy(self.demo, str(seed), dst)
        return dst

    def test_the_seed_draws_the_world(self):
        d4, d7, d8 = self.copy(4), self.copy(7), self.copy(8)
        with open(d7) as f:
            self.assertEqual(
                [x for x in f.read().splitlines() if x.startswith("seed:")], ["seed: 7"]
            )
        self.assertEqual(
            self.tool("--check", d7).strip(),
            "demo: 8 agents, 4 dynamic obstacles, 4 static, timeout 90 s",
        )
        self.assertEqual(self.tool("--agents", d7), self.tool("--agents", self.demo))
        self.assertEqual(self.tool("--obstacles", d4), self.tool("--obstacles", self.demo))
        o7 = self.tool("--obstacles", d7)
        self.assertEqual(len(o7.splitlines()), 8)
        self.assertNotEqual(o7, self.tool("--obstacles", self.demo))
        self.assertNotEqual(o7, self.tool("--obstacles", d8))
        again = os.path.join(self.dir, "again.yaml")
        scenario.seeded_copy(self.demo, "7", again)
        self.assertEqual(self.tool("--obstacles", again), o7)

    def test_no_seed_no_name_and_a_relative_octomap(self):
        src = os.path.join(self.dir, "src")
        os.makedirs(src)
        open(os.path.join(src, "map.bt"), "w").close()
        with open(os.path.join(src, "w.yaml"), "w") as f:
            f.write(
                "formation: {type: circle, agents: 2, radius: 3, z: 1}\nobstacles:\n"
                "  random: {dynamic: 2, pillars: 1, radius: 3}\n  octomap: map.bt\n"
            )
        dst = os.path.join(self.dir, "w3.yaml")
        scenario.seeded_copy(os.path.join(src, "w.yaml"), "3", dst)
        with open(dst) as f:
            lines = f.read().splitlines()
        self.assertIn("seed: 3", lines)
        self.assertIn(f"  octomap: {src}/map.bt", lines)
        self.assertEqual(
            self.tool("--check", dst).strip(),
            "w: 2 agents, 2 dynamic obstacles, 1 static, timeout 60 s",
        )

    def test_an_invalid_copy_is_refused(self):
        bad = os.path.join(self.dir, "bad.yaml")
        with open(bad, "w") as f:
            f.write("formation: {type: circle, agents: 0, radius: 3}\n")
        with self.assertRaisesRegex(ScenarioError, "not a valid scenario") as e:
            scenario.seeded_copy(bad, "1", os.path.join(self.dir, "bad1.yaml"))
        self.assertEqual(e.exception.code, 1)
        self.assertEqual(sorted(os.listdir(self.dir)), ["bad.yaml"])
