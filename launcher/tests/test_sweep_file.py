"""Sweep files: parsing, the errors that name the key, {run}/{seed}/{out} and the vars, the
committed sweeps' cells, and cell selection."""
import os
import tempfile
import textwrap
import unittest

from mader_launch import paths, sweep, sweepfile


def load_text(text):
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(textwrap.dedent(text))
    try:
        return sweepfile.load(f.name)
    finally:
        os.unlink(f.name)


GOOD = """
sweep: demo
runs: 3
seed: 5
vars:
  base: --agents 4 --seed {run} --rate 1
columns: faults
cells:
  - {name: a, args: "{base} --mode mader"}
  - {name: b, args: [--scenario, "{out}/x.yaml", --seed, "{seed}"]}
"""


class ParseTest(unittest.TestCase):
    def test_good_file(self):
        s = load_text(GOOD)
        self.assertEqual((s.name, s.runs, s.seed), ("demo", 3, 5))
        cells = s.cells(3, 5)
        self.assertEqual([c.name for c in cells], ["a", "b"])
        # A var standing alone is its words; {run} is filled per run.
        self.assertEqual(cells[0].flags(2, 5, "/o"),
                         ["--agents", "4", "--seed", "2", "--rate", "1", "--mode", "mader"])
        # {seed} is the sweep's seed + run - 1; {out} the output folder.
        self.assertEqual(cells[1].flags(3, 5, "/o"), ["--scenario", "/o/x.yaml", "--seed", "7"])
        self.assertEqual(cells[1].flags(1, 0, "/o")[-1], "0")

    def assertError(self, text, *needles):
        with self.assertRaises(sweepfile.SweepFileError) as cm:
            load_text(text)
        for n in needles:
            self.assertIn(n, str(cm.exception))

    def test_errors_name_the_key(self):
        self.assertError("sweep: x\nrunz: 3\ncolumns: swap\ncells: [{name: a, args: x}]\n",
                         "runz: unknown key")
        self.assertError("sweep: x\nruns: 0\ncolumns: swap\ncells: [{name: a, args: x}]\n",
                         "runs: must be an integer >= 1")
        self.assertError("sweep: x\nruns: two\ncolumns: swap\ncells: [{name: a, args: x}]\n",
                         "runs:")
        self.assertError("runs: 2\ncolumns: swap\ncells: [{name: a, args: x}]\n", "sweep:")
        self.assertError("sweep: x\ncolumns: nope\ncells: [{name: a, args: x}]\n",
                         "cells.columns: must be one of", "'nope'")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: a}]\n",
                         "cells[0] (a).args: missing")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: a, args: x, colour: red}]\n",
                         "cells[0].colour: unknown key")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: a, args: '--seed {rnu}'}]\n",
                         "cells[0] (a).args: unknown placeholder {rnu}")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: a, args: x}, {name: a, args: y}]\n",
                         "two cells named 'a'")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: 'a b', args: x}]\n",
                         "cells[0].name")
        self.assertError("sweep: x\ncolumns: swap\ncells: []\n", "cells.cells: must be a non-empty")
        self.assertError("sweep: x\n", "tables: give exactly one of")
        self.assertError("sweep: x\nplots: --faults\ncolumns: swap\ncells: [{name: a, args: x}]\n",
                         "plots: must be a mapping")
        self.assertError("sweep: x\ntables:\n  - columns: swap\n    extra_columns: [p]\n"
                         "    cells: [{name: a, args: x}]\n",
                         "tables[0].cells[0] (a).extra: must be a list of 1")
        self.assertError("sweep: x\ncolumns: swap\ncells: [{name: a, args: '--x \"unclosed'}]\n",
                         "cells[0] (a).args: cannot split")
        self.assertError("sweep: x\ncolumns: rtt\ncells: [{name: a, program: rtt, args: --bogus}]\n",
                         "cells[0] (a).args: rtt: unknown flag --bogus")
        self.assertError("sweep: x\nfiles: {../up.yaml: x}\ncolumns: swap\ncells: [{name: a, args: x}]\n",
                         "files.../up.yaml: must be a path inside")
        self.assertError("sweep: x\nruns: [2\n", "not YAML (line 3")
        self.assertError("- a\n- b\n", "not a mapping")
        self.assertError("sweep: x\ngenerator: {kind: chaos, agents: 10}\n", "generator.radius")

    def test_missing_file(self):
        with self.assertRaises(sweepfile.SweepFileError) as cm:
            sweepfile.load("/nonexistent/x.yaml")
        self.assertIn("/nonexistent/x.yaml", str(cm.exception))


class CommittedSweepsTest(unittest.TestCase):
    """The named sweeps: each of the old scripts' cells, counts and columns."""

    def cells(self, name, runs=None, seed=None):
        s = sweepfile.load(sweepfile.resolve(name, paths.SWEEPS))
        return s, s.cells(runs or s.runs, s.seed if seed is None else seed)

    def test_counts_and_columns(self):
        want = {"faults": (35, 10, ["faults"]), "safety": (7, 10, ["safety"]),
                "swaps": (3, 10, ["swap"]), "compare": (6, 3, ["swap", "faults"]),
                "paper": (38, 10, ["paper-corridor", "paper-swarm", "paper-square",
                                   "paper-seeds"]),
                "security-cost": (5, 1, ["rtt", "cost-swap"])}
        for name, (n, runs, kinds) in want.items():
            s, cells = self.cells(name)
            self.assertEqual(len(cells), n, name)
            self.assertEqual(s.runs, runs, name)
            self.assertEqual([k for t in s.tables for k in t.kinds], kinds, name)

    def test_faults_cell(self):
        _, cells = self.cells("faults")
        c = {c.name: c for c in cells}["clock50-robust"]
        self.assertEqual(" ".join(c.flags(4, 1, "/o")),
                         "--agents 10 --formation circle --radius 10 --seed 4 --timeout 60 "
                         "--rate 1 --mode robust --clock-offset-ms 0=50 --clock-offset-ms 2=-50 "
                         "--clock-offset-ms 4=50 --clock-offset-ms 6=-50 --clock-offset-ms 8=50 "
                         "--delta-dc-ms 175")

    def test_paper_cells(self):
        s, cells = self.cells("paper")
        c = {c.name: c for c in cells}
        self.assertEqual(c["corridor100-bernstein6"].flags(2, 1, "/o"),
                         ["--scenario", "launch-scripts/scenarios/paper_corridor100.yaml",
                          "--seed", "2", "--config", "/o/config/bernstein6.yaml"])
        self.assertEqual(c["corridor100-bernstein6"].extra, ["7.4 ± 2.36", "22.59 ± 1.33", "3.23"])
        self.assertEqual(c["square8"].flags(3, 1, "/o"),
                         ["--scenario", "launch-scripts/scenarios/square8.yaml"])
        self.assertEqual(s.files["config/minvo6.yaml"], "basis: minvo\nradius: 4\nnum_pol: 6\n")
        for cell in cells:  # every world the cells name is in the tree
            w = cell.flags(1, 1, "/o")[1]
            self.assertTrue(os.path.isfile(os.path.join(paths.ROOT, w)), w)

    def test_chaos_cells(self):
        _, cells = self.cells("chaos", runs=20, seed=7)
        names = [c.name for c in cells]
        mixes = [n for n in names if n.startswith("mix")]
        worlds = [n for n in names if n.startswith("world-w")]
        self.assertEqual(mixes, [f"mix{k}" for k in range(1, 21)])
        self.assertEqual(len(mixes) + len(worlds), len(names))
        self.assertEqual(len(set(names)), len(names))
        for c in cells:
            self.assertEqual(c.runs, 1)
            if c.name.startswith("mix"):  # after its world
                self.assertEqual(len(c.needs), 1)
                self.assertLess(names.index(c.needs[0]), names.index(c.name))


class FakePlan:
    pass


class SelectTest(unittest.TestCase):
    def plan(self, name, runs=None):
        s = sweepfile.load(sweepfile.resolve(name, paths.SWEEPS))
        return sweep.Plan(s, runs or s.runs, s.seed, "/tmp/out", None)

    def test_only_names_patterns_and_needs(self):
        p = self.plan("faults")
        self.assertEqual(len(p.select(None)), 35)
        self.assertEqual([c.name for c in p.select("crash-robust,delay0-mader")],
                         ["delay0-mader", "crash-robust"])  # in the file's order
        self.assertEqual([c.name for c in p.select("delay*-robust")],
                         [f"delay{d}-robust" for d in (0, 50, 100, 200, 300)])
        with self.assertRaises(sweep.UsageError) as cm:
            p.select("crash-robust,nope")
        self.assertIn("no cell 'nope' in faults", str(cm.exception))
        chaos = self.plan("chaos", runs=5)
        names = [c.name for c in chaos.select("mix4,mix2")]
        self.assertEqual([n for n in names if n.startswith("mix")], ["mix2", "mix4"])
        want_worlds = sorted({c.needs[0] for c in chaos.cells if c.name in ("mix2", "mix4")})
        self.assertEqual(sorted(n for n in names if n.startswith("world-")), want_worlds)

    def test_jobs_and_their_folders(self):
        p = self.plan("safety", runs=2)
        jobs = list(p.all_jobs(p.select("demo-r1,sphere16-r1")))
        self.assertEqual([(j.cell.name, j.run) for j in jobs],
                         [("sphere16-r1", 1), ("sphere16-r1", 2), ("demo-r1", 1), ("demo-r1", 2)])
        self.assertEqual(jobs[1].dir, "/tmp/out/sphere16-r1/run2")
        self.assertIn("2", jobs[1].flags[jobs[1].flags.index("--seed") + 1])

    def test_two_trees_alternate(self):
        s = sweepfile.load(sweepfile.resolve("compare", paths.SWEEPS))
        p = sweep.Plan(s, 2, 1, "/tmp/out", "/elsewhere")
        jobs = list(p.all_jobs(p.select("square8")))
        self.assertEqual([(j.tree, j.run) for j in jobs],
                         [("/elsewhere", 1), (paths.ROOT, 1), ("/elsewhere", 2), (paths.ROOT, 2)])
        self.assertEqual(jobs[0].dir, "/tmp/out/other/square8/run1")
        self.assertEqual(jobs[1].dir, "/tmp/out/this/square8/run1")
        self.assertEqual(jobs[0].record()["tree"], "/elsewhere")
        self.assertNotIn("tree", jobs[1].record())


if __name__ == "__main__":
    unittest.main()
