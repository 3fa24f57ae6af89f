"""The run's scenario: from the flags, the copy with the run's seed, the counts of the summary."""
import os
import tempfile
import unittest

from mader_launch import scenario
from mader_launch.scenario import ScenarioError


class ScenarioTest(unittest.TestCase):
    def test_from_flags(self):
        self.assertEqual(scenario.from_flags("circle", "4", "4", "3", "", "0", "0"),
                         "name: circle4\nseed: 3\nformation: {type: circle, agents: 4, radius: 4, z: 1}\n")
        self.assertEqual(scenario.from_flags("square", "8", "5", "1", "60", "2", "0"),
                         "name: square8\nseed: 1\ntimeout: 60\n"
                         "formation: {type: square, agents: 8, radius: 5, z: 1}\n"
                         "obstacles:\n  random: {dynamic: 2, pillars: 0, radius: 5}\n")

    def test_with_seed_replaces_the_seed(self):
        text = "name: demo\nseed: 4\nformation: {type: circle}\n  seed: 9\n"
        self.assertEqual(scenario.with_seed(text, 7, "x", "/src"),
                         "name: demo\nseed: 7\nformation: {type: circle}\n  seed: 9\n")

    def test_with_seed_adds_seed_and_name_and_makes_octomap_absolute(self):
        text = "formation: {type: circle}\nobstacles:\n  octomap: map.bt\n  other: \"/abs.bt\"\n"
        self.assertEqual(scenario.with_seed(text, 3, "w", "/src/dir"),
                         "formation: {type: circle}\nobstacles:\n  octomap: /src/dir/map.bt\n"
                         "  other: \"/abs.bt\"\nseed: 3\nname: w\n")
        self.assertEqual(scenario.with_seed('  octomap: "m.bt"\n', 1, "w", "/d").splitlines()[0],
                         '  octomap: "/d/m.bt"')
        self.assertEqual(scenario.with_seed("  octomap: /abs/m.bt\n", 1, "w", "/d").splitlines()[0],
                         "  octomap: /abs/m.bt")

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
                self.assertEqual(f.read(), "formation: {type: circle, agents: 2, radius: 3, z: 1}\n"
                                           "seed: 5\nname: w\n")
            self.assertEqual([x for x in os.listdir(d) if "tmp" in x], [])
            with self.assertRaisesRegex(ScenarioError, "would overwrite"):
                scenario.seeded_copy(src, "5", src)
            with self.assertRaisesRegex(ScenarioError, "no scenario file"):
                scenario.seeded_copy(os.path.join(d, "none.yaml"), "5", dst)

    def test_counts(self):
        self.assertEqual(scenario.counts("demo: 8 agents, 4 dynamic obstacles, 4 static, timeout 90 s"), (8, 4))
        self.assertEqual(scenario.counts("c: 4 agents, 0 dynamic obstacles, 0 static, timeout 60 s"), (4, 0))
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
