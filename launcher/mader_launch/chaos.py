"""The chaos sweep's generator and table (launcher/sweeps/chaos.yaml, docs/sweeps.md).

Run k of a sweep of seed S flies a mix of faults drawn for it alone: its generator is seeded
with the SHA-256 of "mader-chaos/S/k", and every draw is made from random.Random.random() alone
(the Mersenne Twister's output, fixed across Python versions) through Draws, not through
random's other methods, whose algorithms could change. The bounds of the draws, the world and
the margin of delta_DC are the sweep file's `generator` section; with the file's values the
mixes are those the sweep has always drawn.

The sweep's cells: mix1..mixK (one run each, the mix's swap flags) and, for each distinct world
of those mixes, world-wS-kN: the same world without faults (one run), the reference of the
travel-time ratio. A mix needs its world: selecting mix4 runs its world too."""
import hashlib
import math
import os
import random

from . import report as report_mod
from .results import Value, get, mean, md_header, num

# The keys of the generator section, each with what it must be.
_INT_PAIRS = ("obstacles", "delay_ms", "jitter_ms", "partitions", "partition_size", "kills",
              "clock_agents", "clock_offset_ms")
_REAL_PAIRS = ("loss", "dup", "reorder", "partition_start_s", "partition_length_s", "kill_s",
               "restart_after_s")
_PROBABILITIES = ("p_obstacles", "p_jitter", "p_dup", "p_reorder", "p_partition", "p_kill",
                  "p_clock", "p_hostile")
_INTS = ("world_seeds", "reorder_hold_ms")
_TOP_INTS = ("agents", "radius", "timeout_s", "margin_ms")


class Generator:
    """The parameters of the draws: the world and the bounds (the sweep file's section)."""

    def __init__(self, section, where="generator"):
        """section: the mapping of the sweep file; ValueError names a key that is wrong."""
        if not isinstance(section, dict):
            raise ValueError(f"{where}: must be a mapping")
        known = set(_TOP_INTS) | {"kind", "bounds"}
        for k in section:
            if k not in known:
                raise ValueError(f"{where}.{k}: unknown key (known: {', '.join(sorted(known))})")
        for k in _TOP_INTS:
            setattr(self, k, _int(section, k, where, minimum=1 if k != "margin_ms" else 0))
        b = section.get("bounds")
        if not isinstance(b, dict):
            raise ValueError(f"{where}.bounds: missing or not a mapping")
        w = f"{where}.bounds"
        want = set(_INT_PAIRS) | set(_REAL_PAIRS) | set(_PROBABILITIES) | set(_INTS)
        for k in b:
            if k not in want:
                raise ValueError(f"{w}.{k}: unknown key")
        self.bounds = {}
        for k in _INTS:
            self.bounds[k] = _int(b, k, w, minimum=1)
        for k in _PROBABILITIES:
            x = _real(b, k, w)
            if not 0 <= x <= 1:
                raise ValueError(f"{w}.{k}: a probability must be in [0, 1], not {x}")
            self.bounds[k] = x
        for k in _INT_PAIRS + _REAL_PAIRS:
            self.bounds[k] = _pair(b, k, w, integer=k in _INT_PAIRS)
        if self.bounds["partition_size"][1] >= self.agents or self.bounds["kills"][1] > self.agents \
                or self.bounds["clock_agents"][1] > self.agents:
            raise ValueError(f"{w}: partition_size, kills and clock_agents must fit in "
                             f"{self.agents} agents")

    def delta_dc_ms(self):
        """One delta_DC for the sweep, from the bounds, never from a run's draw: the largest
        delay, plus the largest jitter, plus the reorder hold-back (a copy can get all three),
        plus the largest clock offset between two agents (one at +max, another at -max), plus
        the margin."""
        b = self.bounds
        return (b["delay_ms"][1] + b["jitter_ms"][1] + b["reorder_hold_ms"]
                + (b["clock_offset_ms"][1] - b["clock_offset_ms"][0]) + self.margin_ms)

    def draw(self, seed, k):
        """Run k's mix: a dict of plain numbers and lists."""
        d, b, n = Draws(seed, k), self.bounds, self.agents
        m = {"run": k}
        m["world_seed"] = d.integer(1, b["world_seeds"])
        m["obstacles"] = d.integer(*b["obstacles"]) if d.chance(b["p_obstacles"]) else 0
        m["fault_seed"] = d.integer(1, 2**31 - 1)
        m["delay_ms"] = d.integer(*b["delay_ms"])
        m["jitter_ms"] = d.integer(*b["jitter_ms"]) if d.chance(b["p_jitter"]) else 0
        m["loss"] = d.real(*b["loss"], 2)
        m["dup"] = d.real(*b["dup"], 2) if d.chance(b["p_dup"]) else 0.0
        m["reorder"] = d.real(*b["reorder"], 2) if d.chance(b["p_reorder"]) else 0.0
        m["partitions"] = []
        if d.chance(b["p_partition"]):
            for _ in range(d.integer(*b["partitions"])):
                ids = d.sample(n, d.integer(*b["partition_size"]))
                t0 = d.real(*b["partition_start_s"], 1)
                m["partitions"].append({"ids": ids, "t0": t0,
                                        "t1": round(t0 + d.real(*b["partition_length_s"], 1), 1)})
        m["kills"] = []
        if d.chance(b["p_kill"]):
            for a in d.sample(n, d.integer(*b["kills"])):
                t = d.real(*b["kill_s"], 1)
                m["kills"].append({"id": a, "kill": t,
                                   "restart": round(t + d.real(*b["restart_after_s"], 1), 1)})
        m["clock"] = []
        if d.chance(b["p_clock"]):
            for a in d.sample(n, d.integer(*b["clock_agents"])):
                m["clock"].append({"id": a, "ms": d.integer(*b["clock_offset_ms"])})
        m["hostile"] = d.chance(b["p_hostile"])
        return m

    def world_args(self, m):
        """The swap flags of the run's world, without faults (the fault-free run's)."""
        return ["--agents", str(self.agents), "--formation", "circle", "--radius",
                str(self.radius), "--seed", str(m["world_seed"]), "--obstacles",
                str(m["obstacles"]), "--timeout", str(self.timeout_s), "--rate", "1",
                "--mode", "robust", "--delta-dc-ms", _g(self.delta_dc_ms())]

    def swap_args(self, m):
        """The swap flags of the run: its world, then every fault drawn."""
        a = self.world_args(m) + ["--fault-seed", str(m["fault_seed"]),
                                  "--delay-ms", str(m["delay_ms"])]
        if m["jitter_ms"]:
            a += ["--jitter-ms", str(m["jitter_ms"])]
        if m["loss"]:
            a += ["--loss", _g(m["loss"])]
        if m["dup"]:
            a += ["--dup", _g(m["dup"])]
        if m["reorder"]:
            a += ["--reorder", _g(m["reorder"])]
        for p in m["partitions"]:
            a += ["--partition", ",".join(map(str, p["ids"])) + f"@{_g(p['t0'])}-{_g(p['t1'])}"]
        for kl in m["kills"]:
            a += ["--kill", f"{kl['id']}@{_g(kl['kill'])}",
                  "--restart", f"{kl['id']}@{_g(kl['restart'])}"]
        for c in m["clock"]:
            a += ["--clock-offset-ms", f"{c['id']}={c['ms']}"]
        if m["hostile"]:
            # Hostile input runs authenticated (docs/security.md): in plain mode a forger takes
            # over the id of an agent that is dead once its lease expires (trust on first use),
            # a limit of plain mode, not of the protocol; the forger has a certificate of its own.
            a += ["--secure", "--hostile", "--hostile-auth"]
        return a

    def cells(self, seed, runs):
        """The sweep's cells as (name, swap flags, needs): mix1..mixK, each after its world
        when that world is new (the order they run in)."""
        out, worlds = [], set()
        for k in range(1, runs + 1):
            m = self.draw(seed, k)
            w = world_cell(m)
            if w not in worlds:
                worlds.add(w)
                out.append((w, self.world_args(m), []))
            out.append((f"mix{k}", self.swap_args(m), [w]))
        return out


class Draws:
    """Draws from random.Random.random() only."""

    def __init__(self, seed, k):
        h = hashlib.sha256(f"mader-chaos/{seed}/{k}".encode()).digest()
        self.rng = random.Random(int.from_bytes(h[:8], "big"))

    def real(self, lo, hi, digits):
        return round(lo + (hi - lo) * self.rng.random(), digits)

    def integer(self, lo, hi):  # lo..hi, both included
        return min(hi, lo + int(self.rng.random() * (hi - lo + 1)))

    def chance(self, p):
        return self.rng.random() < p

    def sample(self, n, k):  # k distinct of 0..n-1, sorted (a partial Fisher-Yates)
        items = list(range(n))
        for i in range(k):
            j = self.integer(i, n - 1)
            items[i], items[j] = items[j], items[i]
        return sorted(items[:k])


def _int(d, k, where, minimum=None):
    x = d.get(k)
    if isinstance(x, bool) or not isinstance(x, int):
        raise ValueError(f"{where}.{k}: missing or not an integer")
    if minimum is not None and x < minimum:
        raise ValueError(f"{where}.{k}: must be at least {minimum}, not {x}")
    return x


def _real(d, k, where):
    x = d.get(k)
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"{where}.{k}: missing or not a number")
    return x


def _pair(d, k, where, integer):
    x = d.get(k)
    kind = int if integer else (int, float)
    if not (isinstance(x, list) and len(x) == 2
            and all(isinstance(v, kind) and not isinstance(v, bool) for v in x) and x[0] <= x[1]):
        raise ValueError(f"{where}.{k}: must be [LO, HI] ({'integers' if integer else 'numbers'},"
                         f" LO <= HI)")
    return tuple(x)


def _g(x):
    return f"{x:g}"


def world_cell(m):
    """The cell of a run's world without faults: its seed and its obstacles."""
    return f"world-w{m['world_seed']}-k{m['obstacles']}"


def mix_text(m):
    """Compact and complete: world, then every fault drawn (nothing listed: not drawn)."""
    parts = [f"seed {m['world_seed']}", f"{m['obstacles']} obst", f"fseed {m['fault_seed']}",
             f"d{m['delay_ms']}"]
    if m["jitter_ms"]:
        parts.append(f"j{m['jitter_ms']}")
    parts.append(f"loss {_g(m['loss'])}")
    if m["dup"]:
        parts.append(f"dup {_g(m['dup'])}")
    if m["reorder"]:
        parts.append(f"reord {_g(m['reorder'])}")
    for p in m["partitions"]:
        parts.append("part " + ",".join(map(str, p["ids"])) + f"@{_g(p['t0'])}-{_g(p['t1'])}")
    for kl in m["kills"]:
        parts.append(f"kill {kl['id']}@{_g(kl['kill'])}-{_g(kl['restart'])}")
    if m["clock"]:
        parts.append("clk " + ",".join(f"{c['id']}:{c['ms']:+d}" for c in m["clock"]))
    if m["hostile"]:
        parts.append("hostile (secure)")
    return "; ".join(parts)


# ---------------------------------------------------------------- the table

COLUMNS = ["run", "mix", "collisions", "with a dead agent", "at goal", "travel s",
           "fault-free s", "ratio", "ack_missing", "emergency", "end"]


def _arrivals(r):
    """{agent id: arrival time} over the agents that reached their goal."""
    return {a["id"]: a["arrival_time"] for a in r.get("agents", [])
            if a.get("reached") and a.get("arrival_time") is not None}


def _fmt(x):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def _v(x):
    return Value(_fmt(x), None if isinstance(x, float) and math.isnan(x) else x)


class Totals:
    def __init__(self):
        self.done = self.live_free = self.all_free = self.at_goal = self.agents = 0
        self.dead = self.live = self.ack = self.emergency = self.timeouts = self.starved = 0
        self.ratios = []


def table(gen, seed, runs, report_of):
    """The rows (lists of Value) of mixes 1..runs and their Totals. report_of(cell) is the
    report of a cell's finished run, or None."""
    rows, tot, base_cache = [], Totals(), {}
    for k in range(1, runs + 1):
        m = gen.draw(seed, k)
        r = report_of(f"mix{k}")
        w = world_cell(m)
        if w not in base_cache:
            base_cache[w] = report_of(w)
        base = base_cache[w]
        head = [Value(str(k), k), Value(mix_text(m), m)]
        if r is None:
            rows.append(head + [Value("not run", None)] + [Value("", None)] * 8)
            continue
        tot.done += 1
        events = int(num(get(r, "safety", "collision_events"), 0))
        dead = int(num(get(r, "safety", "dead_agent_events"), 0))
        live = events - dead
        arr = _arrivals(r)
        barr = _arrivals(base) if base else {}
        both = [i for i in arr if i in barr]
        # The ratio over the same agents: those that arrived in both runs.
        ratio = (mean(arr[i] for i in both) / mean(barr[i] for i in both)) if both else math.nan
        if not math.isnan(ratio):
            tot.ratios.append(ratio)
        ack = int(num(get(r, "compute", "outcomes", "ack_missing"), 0))
        emerg = int(num(get(r, "compute", "outcomes", "emergency_commit"), 0))
        end = r.get("end_reason", "?")
        tot.live_free += live == 0
        tot.all_free += events == 0
        tot.dead += dead
        tot.live += live
        tot.at_goal += len(arr)
        tot.agents += len(r.get("agents", [])) or gen.agents
        tot.ack += ack
        tot.emergency += emerg
        tot.timeouts += end == "timeout"
        tot.starved += bool(r.get("starved"))
        rows.append(head + [Value(str(live), live), Value(str(dead), dead),
                            Value(str(len(arr)), len(arr)), _v(mean(arr.values())),
                            _v(mean(barr.values())), _v(ratio), Value(str(ack), ack),
                            Value(str(emerg), emerg),
                            Value(end + (" (starved)" if r.get("starved") else ""), end)])
    return rows, tot


def totals_text(tot, runs):
    ok = lambda c: "met" if c else "NOT met"  # noqa: E731
    lines = [f"Totals over {tot.done} of {runs} runs:", ""]
    if not tot.done:
        return lines
    pct = 100.0 * tot.at_goal / tot.agents if tot.agents else math.nan
    lines += [
        f"- collision-free, not counting collisions with a dead agent: {tot.live_free} of "
        f"{tot.done} ({tot.live} events in all); target every run: {ok(tot.live_free == tot.done)}",
        f"- collision-free, counting them: {tot.all_free} of {tot.done} ({tot.dead} events with "
        f"a dead agent)",
        f"- agents at goal within the timeout: {tot.at_goal} of {tot.agents} ({pct:.1f}%); "
        f"target >= 99%: {ok(pct >= 99.0)}",
        f"- runs that timed out: {tot.timeouts}; runs whose agents were starved of CPU: "
        f"{tot.starved}"]
    if tot.ratios:
        lines.append(f"- travel time against the fault-free run: mean ratio "
                     f"{sum(tot.ratios) / len(tot.ratios):.2f}, max {max(tot.ratios):.2f}")
    lines.append(f"- ack_missing {tot.ack}, emergency commits {tot.emergency} in all")
    return lines


def totals_json(tot, runs):
    return {"runs": runs, "done": tot.done, "collision_free_live": tot.live_free,
            "collision_free": tot.all_free, "live_events": tot.live, "dead_agent_events": tot.dead,
            "agents_at_goal": tot.at_goal, "agents": tot.agents, "timeouts": tot.timeouts,
            "starved": tot.starved, "ack_missing": tot.ack, "emergency_commits": tot.emergency,
            "ratio_mean": sum(tot.ratios) / len(tot.ratios) if tot.ratios else None,
            "ratio_max": max(tot.ratios) if tot.ratios else None}


def bounds_text(gen, seed):
    """What every run is and the bounds of its draws (the results page's text)."""
    b, ddc = gen.bounds, gen.delta_dc_ms()
    co = b["clock_offset_ms"]
    return [
        f"Every run: {gen.agents} agents on a circle of radius {gen.radius} m flying to the "
        f"antipodal points, robust mode, rate 1, timeout {gen.timeout_s} s, and a mix of faults "
        f"drawn for it from a seeded generator (seed {seed}; run k's mix is a function of the "
        "seed and k alone, `--list` prints it). The bounds of the draws, each fault present "
        "with the probability given:",
        "",
        f"- delay {b['delay_ms'][0]}-{b['delay_ms'][1]} ms (every run); jitter (p "
        f"{b['p_jitter']}) uniform of width {b['jitter_ms'][0]}-{b['jitter_ms'][1]} ms; loss "
        f"{b['loss'][0]:g}-{b['loss'][1]:g} (every run);",
        f"  duplication (p {b['p_dup']}) {b['dup'][0]:g}-{b['dup'][1]:g}; reordering (p "
        f"{b['p_reorder']}) {b['reorder'][0]:g}-{b['reorder'][1]:g}, hold-back "
        f"{b['reorder_hold_ms']} ms;",
        f"- partitions (p {b['p_partition']}): {b['partitions'][0]} or {b['partitions'][1]}, "
        f"each cutting {b['partition_size'][0]}-{b['partition_size'][1]} agents from the rest, "
        f"from t = {b['partition_start_s'][0]:g}-{b['partition_start_s'][1]:g} s for "
        f"{b['partition_length_s'][0]:g}-{b['partition_length_s'][1]:g} s;",
        f"- kills (p {b['p_kill']}): {b['kills'][0]}-{b['kills'][1]} agents killed (SIGKILL) at "
        f"t = {b['kill_s'][0]:g}-{b['kill_s'][1]:g} s and restarted "
        f"{b['restart_after_s'][0]:g}-{b['restart_after_s'][1]:g} s later;",
        f"- clock offsets (p {b['p_clock']}): {b['clock_agents'][0]}-{b['clock_agents'][1]} "
        f"agents, {co[0]}..{co[1]} ms each;",
        f"- hostile input (p {b['p_hostile']}, `--hostile`, every kind), run with `--secure` and "
        "a forger that has a certificate of its own (`--hostile-auth`, docs/faults-design.md, "
        f"\"Hostile input\"); dynamic obstacles (p {b['p_obstacles']}): "
        f"{b['obstacles'][0]}-{b['obstacles'][1]} trefoils (`--obstacles K`);",
        f"- the world's seed 1-{b['world_seeds']} (where the trefoils are); the faults' own seed "
        "drawn apart.",
        "",
        f"**delta_DC = {ddc} ms for every run**, from the bounds, not from a run's draw: the "
        f"largest delay ({b['delay_ms'][1]}) + the largest jitter ({b['jitter_ms'][1]}) + the "
        f"reorder hold-back ({b['reorder_hold_ms']}; one copy can get all three) + the largest "
        f"clock offset between two agents ({co[1] - co[0]}: one at {co[1]:+d}, one at "
        f"{co[0]:+d}) + a margin of {gen.margin_ms} ms (docs/faults-design.md, \"The chaos "
        "sweep\").",
        "",
        "Columns: collisions by the monitor's dense check with every agent alive, and apart "
        "those involving an agent while it was dead (report.json `safety.dead_agent_events`); "
        f"agents at their goal at the end, of {gen.agents}; travel time, the mean arrival time "
        "over the agents that arrived; the same for the run's world without faults (its "
        "world-* cell: same world seed and obstacles, same delta_DC and timeout, robust mode, "
        "no fault flag); the ratio of the two, over the agents that arrived in both; the "
        "iterations whose candidate was held back for want of an acknowledgement "
        "(`ack_missing`) and the emergency commits (`emergency_commit`); why the run ended.",
    ]


MIX_LEGEND = ("Mix: world seed, dynamic obstacles, the faults' seed, delay dN ms, jitter jN ms, "
              "loss, duplication, reordering, partitions IDS@T0-T1 (s), kills ID@KILL-RESTART (s), "
              "clock offsets ID:MS, hostile.")


def report_reader(run_dir_of, is_done):
    """report_of(cell) for table(): the report of the cell's one run when it is done."""
    def report_of(cell):
        d = run_dir_of(cell)
        if not is_done(cell):
            return None
        try:
            return report_mod.load(os.path.join(d, "report.json"))
        except report_mod.ReportError:
            return None
    return report_of


__all__ = ["Generator", "Draws", "mix_text", "world_cell", "table", "totals_text",
           "totals_json", "bounds_text", "COLUMNS", "MIX_LEGEND", "md_header", "report_reader"]
