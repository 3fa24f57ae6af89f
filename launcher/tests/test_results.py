"""Aggregation of hand-written report.json files into rows (results.py), values computed here
by hand: the paper's columns (mean ± sample sd, runs that did not complete left out of the
times, minima over the runs, runs without a report counted apart), the swap, faults and safety
columns, the quantile, and the headers."""
import json
import math
import os
import shutil
import tempfile
import unittest

from mader_launch import results


def paper_report(all_reached, completion, stops, distance, events, box, euclid, first_dep,
                 last_dep, first_arr, agents, rate=1, end="all_at_goal", starved=False):
    return {"swarm": {"all_reached": all_reached, "completion_time": completion,
                      "total_stops": stops, "total_distance": distance,
                      "first_departure": first_dep, "last_departure": last_dep,
                      "first_arrival": first_arr},
            "safety": {"collision_events": events, "min": {"ratio": box},
                       "agent_agent_euclidean": {"ratio": euclid}},
            "agents": agents, "starved": starved, "rate": rate, "end_reason": end}


def one_at(reached, vx):
    return [{"reached": reached, "mean_velocity": [vx, 0.1, 0.0]}]


TWO = [{"reached": True, "mean_velocity": [1, 0, 0]}, {"reached": True, "mean_velocity": [-1, 0, 0]}]


class Folders(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.dir)

    def put(self, name, rep):
        d = os.path.join(self.dir, name)
        os.makedirs(d, exist_ok=True)
        if rep is not None:
            with open(os.path.join(d, "report.json"), "w") as f:
                f.write(rep if isinstance(rep, str) else json.dumps(rep))
        return d

    def row(self, kind, label, *names, missing=0):
        warnings = []
        r = results.row(kind, label, [os.path.join(self.dir, n) for n in names], missing,
                        warnings.append)
        return results.md_row(r), warnings


class PaperTest(Folders):
    def setUp(self):
        super().setUp()
        self.put("a", paper_report(True, 16, 1, 75, 0, 2.5, None, 0.5, 0.5, 16, one_at(True, 4.0)))
        self.put("b", paper_report(True, 18, 3, 76, 2, 0.8, None, 0.4, 0.4, 18, one_at(True, 5.0),
                                   starved=True))
        self.put("c", paper_report(False, None, 5, 60, 0, 1.9, None, 0.6, 0.6, None,
                                   one_at(False, None), rate=0.5, end="timeout"))
        self.put("cut", paper_report(True, 16, 1, 75, 0, 2.5, None, 0.5, 0.5, 16,
                                     one_at(True, 4.0), end="interrupted"))
        self.put("d", paper_report(True, 10, 1, 80, 0, 1.1, 1.6, 0.5, 2.5, 8, TWO))
        self.put("e", paper_report(True, 11, 0, 84, 0, 1.2, 1.5, 0.7, 2.3, 9, TWO))
        self.put("empty", None)
        self.put("broken", '{"agents": []}')

    def test_corridor(self):
        # Stops 1, 3, 5: 3 ± 2; times 16, 18 (c did not arrive): 17 ± 1.41; vx 4, 5: 4.5 ± 0.71.
        self.assertEqual(self.row("paper-corridor", "c50", "a", "b", "c")[0],
                         "| c50 | 3 | 0.5, 1 | 3.00 ± 2.00 | 17.00 ± 1.41 | 4.50 ± 0.71 | 2/3 | 2 "
                         "| 2/3 | 1 |")
        # One run: no sd.
        self.assertEqual(self.row("paper-corridor", "c", "a")[0],
                         "| c | 1 | 1 | 1.00 ± - | 16.00 ± - | 4.00 ± - | 1/1 | 0 | 1/1 | 0 |")

    def test_bad_reports_counted_apart(self):
        # A folder without a report, a broken report and an interrupted run are not runs.
        text, warnings = self.row("paper-corridor", "c", "a", "empty", "broken", "cut")
        self.assertEqual(text, "| c | 1 (+3 without report) | 1 | 1.00 ± - | 16.00 ± - | "
                         "4.00 ± - | 1/1 | 0 | 1/1 | 0 |")
        joined = "\n".join(warnings)
        self.assertIn("empty/report.json", joined)
        self.assertIn("broken/report.json", joined)
        self.assertIn("cut/report.json: the run was interrupted", joined)
        # Runs not done (no folder) are counted with them.
        self.assertIn("| c | 1 (+5 without report) |",
                      self.row("paper-corridor", "c", "a", "empty", "broken", "cut",
                               missing=2)[0])

    def test_square(self):
        # Means of the departures (0.6, 2.4), the first arrival (8.5), the execution
        # (10 - 0.5, 11 - 0.7: 9.9), the total (10.5) and the distance (82); the safety ratios
        # are minima over the runs.
        self.assertEqual(self.row("paper-square", "sq", "d", "e")[0],
                         "| sq | 2 | 1 | 0.600 | 2.400 | 8.500 | 9.900 | 10.500 | 82.000 | 1.500 "
                         "| 1.100 | 2/2 | 2/2 | 0 |")

    def test_swarm(self):
        # Stops per agent 0.5, 0, 0.5: 0.333 ± 0.289; completion 10, 11, 10: 10.33 ± 0.58.
        self.assertEqual(self.row("paper-swarm", "s", "d", "e", "d")[0],
                         "| s | 3 | 1 | 0.333 ± 0.289 | 3/3 | 0 | 100.0 | 10.33 ± 0.58 | 1.100 | 0 |")
        self.assertEqual(self.row("paper-swarm", "s", "d", "e")[0],
                         "| s | 2 | 1 | 0.250 ± 0.354 | 2/2 | 0 | 100.0 | 10.50 ± 0.71 | 1.100 | 0 |")
        # Agents at goal over all runs: b's one agent and c's none.
        self.assertEqual(self.row("paper-swarm", "s", "b", "c")[0],
                         "| s | 2 | 0.5, 1 | 4.000 ± 1.414 | 1/2 | 2 | 50.0 | 18.00 ± - | 0.800 | 1 |")

    def test_seeds(self):
        self.assertEqual(self.row("paper-seeds", "demo", "d", "e")[0],
                         "| demo | 2 | 1 | 2/2 | 2/2 | 0 | 4/4 | 10.50 | 1.100 | 0 |")

    def test_headers_match_rows(self):
        for kind in results.KINDS:
            header = results.md_header(results.COLUMNS[kind]).splitlines()
            text, _ = self.row(kind, "x", "d")
            self.assertEqual(header[0].count("|"), text.count("|"), kind)
            self.assertEqual(header[1].count("|"), text.count("|"), kind)
        self.assertEqual(results.md_header(results.COLUMNS["paper-corridor"]).splitlines()[0],
                         "| cell | runs | rate | stops | time to goal s | mean vx m/s | "
                         "collision-free runs | collision events | runs at goal | starved runs |")
        with self.assertRaises(ValueError):
            results.row("nope", "x", [])


def swap_report(seed, reached=True):
    """A report whose figures are simple functions of seed."""
    return {"swarm": {"all_reached": reached, "completion_time": 10.0 + seed if reached else None,
                      "total_distance": 100.0 + seed, "total_stops": seed,
                      "collision_free_percent": 100.0 - 10 * (seed % 2)},
            "safety": {"collision_events": seed % 2, "min": {"ratio": 1.0 + seed / 10}},
            "compute": {"total_ms": {"median": 5.0 * seed, "p95": 50.0 * seed},
                        "commit_rate": 0.5 + seed / 10,
                        "share": {"share_median": 0.1 * seed, "over_budget_fraction": 0.01,
                                  "deadline_fraction": 0.02 * seed},
                        "outcomes": {"escape_committed": seed}},
            "agents": [{"id": 0, "reached": True, "arrival_time": 9.0 + seed,
                        "max_position_jump": 1e-15 * seed},
                       {"id": 1, "reached": reached, "arrival_time": 11.0 + seed if reached else None}],
            "workspace": {"violations": seed - 1}, "starved": seed == 3,
            "faults": {"late": 10 * seed, "dropped": 100 * seed}, "rejected_samples": seed}


class SwapFaultsSafetyTest(Folders):
    def setUp(self):
        super().setUp()
        for s in (1, 2):
            self.put(f"r{s}", swap_report(s))
        self.put("r3", swap_report(3, reached=False))

    def test_swap(self):
        # Clean: runs 2 only (events 1, 0, 1); reached: 1 and 2; completion 11, 12.
        # cf agents 90, 100, 90: 93.3; distance 101, 102, 103: 102.0; stops 2.00; min ratio 1.1;
        # compute medians 5, 10, 15: median 10.0; p95 50, 100, 150: 100.0; commit 0.6 0.7 0.8.
        self.assertEqual(self.row("swap", "x", "r1", "r2", "r3")[0],
                         "| x | 3 | 1 | 2 | 93.3 | 11.50, 11.50 | 102.0 | 2.00 | 1.100 | "
                         "10.0 / 100.0 | 0.700 |")

    def test_faults(self):
        # Travel: run 1 (10 + 12) / 2 = 11, run 2: 12, run 3 (agent 0 only): 12; mean 11.67.
        # Late 10, 20, 30: 20.0; dropped 200.0; rejected 2.0; max jump 3e-15.
        self.assertEqual(self.row("faults", "x", "r1", "r2", "r3")[0],
                         "| x | 3 | 1 | 93.3 | 2 | 11.67 | 2.00 | 20.0 | 200.0 | 2.0 | 3e-15 | 1.100 |")

    def test_safety(self):
        # Events 2, violations 0 + 1 + 2, at goal 2 + 2 + 1 of 6, completion median 11.50,
        # share median 0.2, late % (1 + 2, 1 + 4, 1 + 6): median 5.0, starved 1, escapes 2.0.
        self.assertEqual(self.row("safety", "x", "r1", "r2", "r3")[0],
                         "| x | 3 | 1 | 2 | 3 | 5/6 | 11.50 | 1.100 | 0.20 | 5.0 | 1 | 2.0 |")

    def test_no_completed_run(self):
        # C's printf of NaN: "nan" where the old tables had it.
        text, _ = self.row("swap", "x", "r3")
        self.assertIn("| nan, nan |", text)

    def test_json_figures(self):
        r = results.row("faults", "x", [os.path.join(self.dir, n) for n in ("r1", "r2")])
        cols = dict(zip(results.COLUMNS["faults"], (v.raw for v in r)))
        self.assertEqual(cols["cell"], "x")
        self.assertAlmostEqual(cols["mean travel time s"], 11.5)
        self.assertEqual(cols["collision-free runs"], 1)
        json.dumps(cols)  # every figure is JSON (no NaN)


class StatisticsTest(unittest.TestCase):
    def test_quantile_and_sd(self):
        self.assertEqual(results.median([3, 1, 2]), 2)
        self.assertEqual(results.median([4, 1, 2, 3]), 2.5)
        self.assertAlmostEqual(results.quantile([0, 10], 0.95), 9.5)
        self.assertTrue(math.isnan(results.median([math.nan])))
        self.assertEqual(results.median([math.nan, 5]), 5)
        self.assertAlmostEqual(results.stddev([1, 3, 5]), 2.0)
        self.assertTrue(math.isnan(results.stddev([1])))
        self.assertTrue(math.isnan(results.mean([1, math.nan])))


if __name__ == "__main__":
    unittest.main()
