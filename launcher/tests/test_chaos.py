"""The chaos sweep: the mixes against the known outputs of the sweep's earlier generator
(tests/data/chaos_list_seed1.txt: its 100 mixes of seed 1, "run K|WORLD|MIX|SWAP ARGS"), the
same for the same seed and different for another, run k's mix independent of the runs, 1000
draws within the bounds the sweep states (checked against numbers written here, not against
the file), delta_DC, and the table from hand-written reports (collisions with a dead agent
apart, the ratio over the agents that arrived in both runs, unfinished runs not counted)."""
import json
import os
import shutil
import tempfile
import unittest

from mader_launch import chaos, paths, sweepfile
from mader_launch.sweep import Job, mark_done

HERE = os.path.dirname(os.path.abspath(__file__))


def load():
    s = sweepfile.load(sweepfile.resolve("chaos", paths.SWEEPS))
    return s, s.generator


class MixTest(unittest.TestCase):
    def test_known_outputs(self):
        _, gen = load()
        with open(os.path.join(HERE, "data", "chaos_list_seed1.txt")) as f:
            known = f.read().splitlines()
        self.assertEqual(len(known), 100)
        for k, line in enumerate(known, 1):
            name, world, mix, args = line.split("|")
            m = gen.draw(1, k)
            self.assertEqual(name, f"run {k}")
            self.assertEqual(chaos.world_cell(m), "world-" + world)
            self.assertEqual(chaos.mix_text(m), mix, k)
            self.assertEqual(" ".join(gen.swap_args(m)), args, k)
            self.assertTrue(args.startswith(" ".join(gen.world_args(m)) + " --fault-seed "))

    def test_deterministic_and_independent(self):
        _, gen = load()
        a = [gen.swap_args(gen.draw(7, k)) for k in range(1, 21)]
        self.assertEqual(a, [gen.swap_args(gen.draw(7, k)) for k in range(1, 21)])
        self.assertNotEqual(a, [gen.swap_args(gen.draw(8, k)) for k in range(1, 21)])
        cells20 = {n: args for n, args, _ in gen.cells(7, 20)}
        cells5 = {n: args for n, args, _ in gen.cells(7, 5)}
        self.assertEqual(cells20["mix5"], cells5["mix5"])
        self.assertEqual(gen.delta_dc_ms(), 575)

    def test_1000_draws_within_bounds(self):
        _, gen = load()
        seen = dict.fromkeys(["jitter", "dup", "reorder", "partition", "kill", "clock",
                              "hostile", "obstacles"], 0)
        for k in range(1, 1001):
            a = gen.swap_args(gen.draw(11, k))

            def values(flag):
                return [a[j + 1] for j in range(len(a)) if a[j] == flag]

            def one(flag):
                v = values(flag)
                self.assertEqual(len(v), 1, (k, flag))
                return v[0]
            self.assertEqual((one("--agents"), one("--radius"), one("--formation")),
                             ("10", "10", "circle"))
            self.assertEqual((one("--mode"), one("--rate"), one("--timeout")), ("robust", "1", "90"))
            self.assertEqual(one("--delta-dc-ms"), "575")
            self.assertTrue(1 <= int(one("--seed")) <= 4)
            n = int(one("--obstacles"))
            self.assertTrue(0 <= n <= 3)
            seen["obstacles"] += n > 0
            self.assertTrue(0 <= int(one("--delay-ms")) <= 300)
            for flag, lo, hi, key in [("--jitter-ms", 10, 50, "jitter"), ("--dup", 0.05, 0.3, "dup"),
                                      ("--reorder", 0.05, 0.3, "reorder")]:
                v = values(flag)
                self.assertTrue(len(v) <= 1 and all(lo <= float(x) <= hi for x in v), (k, flag))
                seen[key] += bool(v)
            loss = values("--loss")
            self.assertTrue(len(loss) <= 1 and all(0 < float(x) <= 0.4 for x in loss))
            parts = values("--partition")
            self.assertTrue(len(parts) <= 2)
            seen["partition"] += bool(parts)
            for p in parts:
                ids, span = p.split("@")
                ids = [int(x) for x in ids.split(",")]
                t0, t1 = (float(x) for x in span.split("-"))
                self.assertTrue(1 <= len(ids) <= 5 and len(set(ids)) == len(ids)
                                and all(0 <= x <= 9 for x in ids))
                self.assertTrue(1.0 <= t0 <= 10.0 and 1.0 - 1e-9 <= t1 - t0 <= 4.0 + 1e-9)
            kills, restarts = values("--kill"), values("--restart")
            self.assertTrue(len(kills) == len(restarts) <= 3)
            seen["kill"] += bool(kills)
            for kk, rr in zip(kills, restarts):
                ka, kt = kk.split("@")
                ra, rt = rr.split("@")
                self.assertEqual(ka, ra)
                self.assertTrue(2.0 <= float(kt) <= 10.0
                                and 1.0 - 1e-9 <= float(rt) - float(kt) <= 5.0 + 1e-9)
            offs = values("--clock-offset-ms")
            self.assertTrue(len(offs) <= 4)
            seen["clock"] += bool(offs)
            self.assertTrue(all(-50 <= int(x.split("=")[1]) <= 50 for x in offs))
            seen["hostile"] += "--hostile" in a
            self.assertEqual("--hostile" in a, "--secure" in a)
            self.assertEqual("--hostile" in a, "--hostile-auth" in a)
        for key, n in seen.items():
            self.assertTrue(100 <= n <= 900, f"{key} drawn in {n} of 1000 runs")

    def test_generator_errors_name_the_key(self):
        _, gen = load()
        import yaml
        with open(sweepfile.resolve("chaos", paths.SWEEPS)) as f:
            data = yaml.safe_load(f)
        data["generator"]["bounds"]["loss"] = [0.4, 0.1]
        with self.assertRaises(sweepfile.SweepFileError) as cm:
            sweepfile.parse("chaos.yaml", data)
        self.assertIn("generator.bounds.loss: must be [LO, HI]", str(cm.exception))
        data["generator"]["bounds"]["loss"] = [0.0, 0.4]
        data["generator"]["bounds"]["p_dup"] = 1.5
        with self.assertRaises(sweepfile.SweepFileError) as cm:
            sweepfile.parse("chaos.yaml", data)
        self.assertIn("generator.bounds.p_dup: a probability", str(cm.exception))
        del data["generator"]["bounds"]["p_dup"]
        with self.assertRaises(sweepfile.SweepFileError) as cm:
            sweepfile.parse("chaos.yaml", data)
        self.assertIn("generator.bounds.p_dup: missing", str(cm.exception))


def chaos_report(events, dead, reached, arrival, step=0.0):
    """Agent i (of 10) arrives at arrival + i step when i < reached."""
    agents = [{"id": i, "reached": i < reached,
               "arrival_time": arrival + step * i if i < reached else None} for i in range(10)]
    return {"safety": {"collision_events": events, "dead_agent_events": dead}, "agents": agents,
            "compute": {"outcomes": {"ack_missing": 7, "emergency_commit": 1}},
            "end_reason": "all_at_goal"}


class TableTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_table_from_reports(self):
        from mader_launch.sweep import Plan, is_done
        from mader_launch import writer
        s, gen = load()
        plan = Plan(s, 2, 5, self.dir, None)
        cells = {c.name: c for c in plan.cells}

        def put(name, rep):
            c = cells[name]
            job = Job(c, 1, paths.ROOT, os.path.join(self.dir, name, "run1"),
                      c.flags(1, 5, self.dir))
            os.makedirs(job.dir)
            with open(os.path.join(job.dir, "report.json"), "w") as f:
                json.dump(rep, f)
            mark_done(job.dir, job.record(), {})
            self.assertTrue(is_done(job.dir, job.record()))
        # The fault-free worlds: agents at 10, 10.1, ..., 10.9 (mean 10.45; 10.4 over 0-8).
        for name in cells:
            if name.startswith("world-"):
                put(name, chaos_report(0, 0, 10, 10, 0.1))
        # Mix 1: 1 live collision and 2 with a dead agent, 9 agents at goal at 15 (its ratio
        # over those 9: 15 / 10.4 = 1.44); mix 2: clean, all at 12 (12 / 10.45 = 1.15).
        put("mix1", chaos_report(3, 2, 9, 15))
        put("mix2", chaos_report(0, 0, 10, 12))
        lines, js = writer.page(plan, "launcher/mader sweep chaos --runs 2 --seed 5", None)
        text = "\n".join(lines)
        rows = [ln for ln in lines if ln.startswith("| 1 |") or ln.startswith("| 2 |")]
        self.assertRegex(rows[0], r"^\| 1 \| [^|]+ \| 1 \| 2 \| 9 \| 15\.00 \| 10\.45 \| 1\.44 \| 7 \| 1 \| "
                                  r"all_at_goal \|$")
        self.assertRegex(rows[1], r"^\| 2 \| [^|]+ \| 0 \| 0 \| 10 \| 12\.00 \| 10\.45 \| 1\.15 \| 7 \| 1 \| "
                                  r"all_at_goal \|$")
        self.assertIn(chaos.mix_text(gen.draw(5, 1)), rows[0])
        self.assertIn("delta_DC = 575 ms for every run", text)
        self.assertIn("not counting collisions with a dead agent: 1 of 2 (1 events in all); "
                      "target every run: NOT met", text)
        self.assertIn("collision-free, counting them: 1 of 2 (2 events with a dead agent)", text)
        self.assertIn("agents at goal within the timeout: 19 of 20 (95.0%); target >= 99%: "
                      "NOT met", text)
        self.assertEqual(js["tables"][0]["totals"]["agents_at_goal"], 19)
        self.assertAlmostEqual(js["tables"][0]["rows"][0]["ratio"], 15 / 10.4)
        # A run without its run.json (interrupted) is not counted as done.
        os.remove(os.path.join(self.dir, "mix2", "run1", "run.json"))
        lines, _ = writer.page(plan, "cmd", None)
        self.assertTrue(any(ln.startswith("| 2 |") and "| not run |" in ln for ln in lines))
        self.assertIn("Totals over 1 of 2 runs:", lines)


if __name__ == "__main__":
    unittest.main()
