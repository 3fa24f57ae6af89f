#!/usr/bin/env python3
"""The chaos sweep's pure parts (launch-scripts/chaos.sh, docs/chaos.md): the mix of faults of
each run, drawn from a seeded generator, its swap.sh arguments, the sweep's one delta_DC from
the bounds of the draws, and the document made from the runs' report.json files.

  chaos.py list SEED RUNS [ONLY]     one line per run: "run K|WORLD|MIX|SWAP ARGS" (ONLY: "1,5")
  chaos.py delta-dc                  the sweep's delta_DC (ms)
  chaos.py doc SEED RUNS OUT CMD     the document, from OUT/run<K>/ and OUT/base/<WORLD>/

Run k's mix is a pure function of (SEED, k): its generator is seeded with the SHA-256 of
"mader-chaos/SEED/k", and every draw is made from random.Random.random() alone (the Mersenne
Twister's output, fixed across Python versions) through the helpers below, not through
random's other methods, whose algorithms could change.
"""
import hashlib
import json
import math
import os
import random
import sys

AGENTS = 10
RADIUS = 10
TIMEOUT_S = 90
# The bounds of the draws (the test of chaos.sh checks every draw against them).
BOUNDS = {
    "world_seeds": 4,           # the world's seed, 1..4
    "obstacles": (1, 3),        # dynamic obstacles (trefoils) when a run has any
    "p_obstacles": 0.3,
    "delay_ms": (0, 300),
    "p_jitter": 0.5,
    "jitter_ms": (10, 50),      # uniform width: extra delay in [0, J)
    "loss": (0.0, 0.4),
    "p_dup": 0.5,
    "dup": (0.05, 0.3),
    "p_reorder": 0.5,
    "reorder": (0.05, 0.3),
    "reorder_hold_ms": 50,      # swap.sh --reorder's hold-back (the shim's default, 0.05 s)
    "p_partition": 0.6,
    "partitions": (1, 2),
    "partition_size": (1, 5),   # agents on one side of the cut (the other side is the rest)
    "partition_start_s": (1.0, 10.0),
    "partition_length_s": (1.0, 4.0),
    "p_kill": 0.5,
    "kills": (1, 3),
    "kill_s": (2.0, 10.0),
    "restart_after_s": (1.0, 5.0),
    "p_clock": 0.5,
    "clock_agents": (1, 4),
    "clock_offset_ms": (-50, 50),
    "p_hostile": 0.3,
}
# delta_DC's margin over the largest delay a message can see (ms): RMADER's 75 ms, the one the
# fault experiments add to the delay (docs/faults.md): the loopback transport, the 5 ms polling
# of the delay check and the scheduling of 10 agents on 2 cores. At delay 0 with that margin
# robust mode was collision-free with no late message in every run.
MARGIN_MS = 75


def delta_dc_ms():
    """One delta_DC for the sweep, from the bounds, never from a run's draw: the largest delay,
    plus the largest jitter, plus the reorder hold-back (a copy can get all three), plus the
    largest clock offset between two agents (one at +max, another at -max), plus the margin."""
    b = BOUNDS
    return (b["delay_ms"][1] + b["jitter_ms"][1] + b["reorder_hold_ms"]
            + (b["clock_offset_ms"][1] - b["clock_offset_ms"][0]) + MARGIN_MS)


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


def draw(seed, k):
    """Run k's mix: a dict of plain numbers and lists."""
    d, b = Draws(seed, k), BOUNDS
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
            ids = d.sample(AGENTS, d.integer(*b["partition_size"]))
            t0 = d.real(*b["partition_start_s"], 1)
            m["partitions"].append({"ids": ids, "t0": t0,
                                    "t1": round(t0 + d.real(*b["partition_length_s"], 1), 1)})
    m["kills"] = []
    if d.chance(b["p_kill"]):
        for a in d.sample(AGENTS, d.integer(*b["kills"])):
            t = d.real(*b["kill_s"], 1)
            m["kills"].append({"id": a, "kill": t,
                               "restart": round(t + d.real(*b["restart_after_s"], 1), 1)})
    m["clock"] = []
    if d.chance(b["p_clock"]):
        for a in d.sample(AGENTS, d.integer(*b["clock_agents"])):
            m["clock"].append({"id": a, "ms": d.integer(*b["clock_offset_ms"])})
    m["hostile"] = d.chance(b["p_hostile"])
    return m


def world(m):
    """The world of a run, the key of its fault-free run: its seed and its obstacles."""
    return f"w{m['world_seed']}-k{m['obstacles']}"


def g(x):
    return f"{x:g}"


def world_args(m):
    """swap.sh arguments of the run's world, without faults (the fault-free run's)."""
    return ["--agents", str(AGENTS), "--formation", "circle", "--radius", str(RADIUS),
            "--seed", str(m["world_seed"]), "--obstacles", str(m["obstacles"]),
            "--timeout", str(TIMEOUT_S), "--rate", "1", "--mode", "robust",
            "--delta-dc-ms", g(delta_dc_ms())]


def swap_args(m):
    a = world_args(m) + ["--fault-seed", str(m["fault_seed"]), "--delay-ms", str(m["delay_ms"])]
    if m["jitter_ms"]:
        a += ["--jitter-ms", str(m["jitter_ms"])]
    if m["loss"]:
        a += ["--loss", g(m["loss"])]
    if m["dup"]:
        a += ["--dup", g(m["dup"])]
    if m["reorder"]:
        a += ["--reorder", g(m["reorder"])]
    for p in m["partitions"]:
        a += ["--partition", ",".join(map(str, p["ids"])) + f"@{g(p['t0'])}-{g(p['t1'])}"]
    for kl in m["kills"]:
        a += ["--kill", f"{kl['id']}@{g(kl['kill'])}", "--restart", f"{kl['id']}@{g(kl['restart'])}"]
    for c in m["clock"]:
        a += ["--clock-offset-ms", f"{c['id']}={c['ms']}"]
    if m["hostile"]:
        # Hostile input runs authenticated (docs/security.md): in plain mode a forger takes over
        # the id of an agent that is dead once its lease expires (trust on first use), which is
        # a limit of plain mode, not of the protocol; the forger has a certificate of its own.
        a += ["--secure", "--hostile", "--hostile-auth"]
    return a


def mix_text(m):
    """Compact and complete: world, then every fault drawn (nothing listed: not drawn)."""
    parts = [f"seed {m['world_seed']}", f"{m['obstacles']} obst", f"fseed {m['fault_seed']}",
             f"d{m['delay_ms']}"]
    if m["jitter_ms"]:
        parts.append(f"j{m['jitter_ms']}")
    parts.append(f"loss {g(m['loss'])}")
    if m["dup"]:
        parts.append(f"dup {g(m['dup'])}")
    if m["reorder"]:
        parts.append(f"reord {g(m['reorder'])}")
    for p in m["partitions"]:
        parts.append("part " + ",".join(map(str, p["ids"])) + f"@{g(p['t0'])}-{g(p['t1'])}")
    for kl in m["kills"]:
        parts.append(f"kill {kl['id']}@{g(kl['kill'])}-{g(kl['restart'])}")
    if m["clock"]:
        parts.append("clk " + ",".join(f"{c['id']}:{c['ms']:+d}" for c in m["clock"]))
    if m["hostile"]:
        parts.append("hostile (secure)")
    return "; ".join(parts)


def parse_only(text, runs):
    """'1,5,7' -> [1, 5, 7]; raises ValueError with the reason."""
    out = []
    for item in text.split(","):
        if not item.isdigit() or not 1 <= int(item) <= runs:
            raise ValueError(f"--only: '{item}' is not a run number in 1..{runs}")
        out.append(int(item))
    return sorted(set(out))


def cmd_list(seed, runs, only):
    for k in only or range(1, runs + 1):
        m = draw(seed, k)
        print(f"run {k}|{world(m)}|{mix_text(m)}|{' '.join(swap_args(m))}")


# ---------------------------------------------------------------- the document

def load(d):
    """A finished run's report (args.txt is written once the run is over), else None."""
    try:
        with open(os.path.join(d, "report.json")) as f:
            r = json.load(f)
        if not os.path.exists(os.path.join(d, "args.txt")):
            return None
        return r
    except (OSError, ValueError):
        return None


def arrivals(r):
    """{agent id: arrival time} over the agents that reached their goal."""
    return {a["id"]: a["arrival_time"] for a in r.get("agents", [])
            if a.get("reached") and a.get("arrival_time") is not None}


def mean(xs):
    xs = list(xs)
    return sum(xs) / len(xs) if xs else math.nan


def fmt(x, f="{:.2f}"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f.format(x)


def cmd_doc(seed, runs, out, command):
    ddc = delta_dc_ms()
    b = BOUNDS
    rows, base_cache = [], {}
    done = live_free = all_free = at_goal = agents = dead_total = live_total = 0
    ack_total = emerg_total = timeouts = starved = 0
    ratios = []
    for k in range(1, runs + 1):
        m = draw(seed, k)
        r = load(os.path.join(out, f"run{k}"))
        w = world(m)
        if w not in base_cache:
            base_cache[w] = load(os.path.join(out, "base", w))
        base = base_cache[w]
        if r is None:
            rows.append(f"| {k} | {mix_text(m)} | not run | | | | | | | | |")
            continue
        done += 1
        sf = r.get("safety", {})
        events = int(sf.get("collision_events", 0))
        dead = int(sf.get("dead_agent_events", 0))
        live = events - dead
        arr = arrivals(r)
        t, n_goal = mean(arr.values()), len(arr)
        barr = arrivals(base) if base else {}
        bt = mean(barr.values())
        # The ratio over the same agents: those that arrived in both runs.
        both = [i for i in arr if i in barr]
        ratio = mean(arr[i] for i in both) / mean(barr[i] for i in both) if both else math.nan
        if not math.isnan(ratio):
            ratios.append(ratio)
        outc = r.get("compute", {}).get("outcomes", {})
        ack, emerg = int(outc.get("ack_missing", 0)), int(outc.get("emergency_commit", 0))
        end = r.get("end_reason", "?")
        live_free += live == 0
        all_free += events == 0
        dead_total += dead
        live_total += live
        at_goal += n_goal
        agents += len(r.get("agents", [])) or AGENTS
        ack_total += ack
        emerg_total += emerg
        timeouts += end == "timeout"
        starved += bool(r.get("starved"))
        rows.append(f"| {k} | {mix_text(m)} | {live} | {dead} | {n_goal} | {fmt(t)} | "
                    f"{fmt(bt)} | {fmt(ratio)} | {ack} | {emerg} | {end}"
                    f"{' (starved)' if r.get('starved') else ''} |")
    pct = 100.0 * at_goal / agents if agents else math.nan
    ok = lambda c: "met" if c else "NOT met"
    L = []
    L.append("# Chaos sweep")
    L.append("")
    L.append(f"Made by `{command}` ({os.cpu_count()} cores, every agent its own process over")
    L.append("Cyclone DDS on loopback, faults injected by the transport shim). How the faults and robust")
    L.append("mode work: docs/faults-design.md; the fixed cells: docs/faults.md.")
    L.append("")
    L.append(f"Every run: {AGENTS} agents on a circle of radius {RADIUS} m flying to the antipodal points,")
    L.append(f"robust mode, rate 1, timeout {TIMEOUT_S} s, and a mix of faults drawn for it from a seeded")
    L.append(f"generator (seed {seed}; run k's mix is a function of the seed and k alone, `--list`")
    L.append("prints it). The bounds of the draws, each fault present with the probability given:")
    L.append("")
    L.append(f"- delay {b['delay_ms'][0]}-{b['delay_ms'][1]} ms (every run); jitter (p {b['p_jitter']}) uniform of width "
             f"{b['jitter_ms'][0]}-{b['jitter_ms'][1]} ms; loss {b['loss'][0]:g}-{b['loss'][1]:g} (every run);")
    L.append(f"  duplication (p {b['p_dup']}) {b['dup'][0]:g}-{b['dup'][1]:g}; reordering (p {b['p_reorder']}) "
             f"{b['reorder'][0]:g}-{b['reorder'][1]:g}, hold-back {b['reorder_hold_ms']} ms;")
    L.append(f"- partitions (p {b['p_partition']}): {b['partitions'][0]} or {b['partitions'][1]}, each cutting "
             f"{b['partition_size'][0]}-{b['partition_size'][1]} agents from the rest,")
    L.append(f"  from t = {b['partition_start_s'][0]:g}-{b['partition_start_s'][1]:g} s for "
             f"{b['partition_length_s'][0]:g}-{b['partition_length_s'][1]:g} s;")
    L.append(f"- kills (p {b['p_kill']}): {b['kills'][0]}-{b['kills'][1]} agents killed (SIGKILL) at t = "
             f"{b['kill_s'][0]:g}-{b['kill_s'][1]:g} s and restarted "
             f"{b['restart_after_s'][0]:g}-{b['restart_after_s'][1]:g} s later;")
    L.append(f"- clock offsets (p {b['p_clock']}): {b['clock_agents'][0]}-{b['clock_agents'][1]} agents, "
             f"{b['clock_offset_ms'][0]}..{b['clock_offset_ms'][1]} ms each;")
    L.append(f"- hostile input (p {b['p_hostile']}, `--hostile`, every kind), run with `--secure` and a forger that")
    L.append("  has a certificate of its own (`--hostile-auth`): in plain mode a forger takes over the id of")
    L.append("  an agent that is dead once its lease expires (docs/faults-design.md, \"Hostile input\");")
    L.append(f"  dynamic obstacles (p "
             f"{b['p_obstacles']}): {b['obstacles'][0]}-{b['obstacles'][1]} trefoils (`--obstacles K`);")
    L.append(f"- the world's seed 1-{b['world_seeds']} (where the trefoils are); the faults' own seed drawn apart.")
    L.append("")
    L.append(f"**delta_DC = {ddc} ms for every run**, from the bounds, not from a run's draw: the largest")
    L.append(f"delay ({b['delay_ms'][1]}) + the largest jitter ({b['jitter_ms'][1]}) + the reorder hold-back "
             f"({b['reorder_hold_ms']}; one copy can get all three)")
    L.append(f"+ the largest clock offset between two agents ({b['clock_offset_ms'][1] - b['clock_offset_ms'][0]}: "
             f"one at {b['clock_offset_ms'][1]:+d}, one at {b['clock_offset_ms'][0]:+d}) + a margin of {MARGIN_MS} ms")
    L.append("(RMADER's, the fault cells': loopback transport, the delay check's 5 ms polling, 10 agents")
    L.append("on 2 cores). Every message then reaches every agent within delta_DC of its stamp, by the")
    L.append("receiver's clock, except what loss and partitions take (which the acknowledged commit")
    L.append("covers, docs/faults-design.md).")
    L.append("")
    L.append(f"Timeout {TIMEOUT_S} s. At 300 ms the slowest agent arrives after about 20 s (docs/faults.md); the")
    L.append("worst mix adds two partitions of 4 s during which nobody commits (8 s), three crashes each")
    L.append("stopping the swarm's commits for up to the 2 s lease, restarted agents waiting 2.2 s before")
    L.append("they plan, and restarts as late as t = 15 s: about 35-40 s in all. 90 s is more than twice")
    L.append("that, so a run that times out is stuck, not slow. Runs with trefoils at rate 1 can be")
    L.append("starved of CPU on 2 cores (swap.sh's default rule would halve the rate; the sweep pins it as")
    L.append("faults.sh does): such runs say so in the last column.")
    L.append("")
    L.append("Columns: collisions by the monitor's dense check (1 ms grid, every pair, docs/design.md)")
    L.append("with every agent alive, and apart those involving an agent while it was dead (from its")
    L.append("kill to its restart: its vehicle flies its last committed plan; report.json")
    L.append("`safety.dead_agent_events`); agents at their goal at the end, of 10; travel time, the mean")
    L.append("arrival time over the agents that arrived; the same for the run's world without faults")
    L.append("(same world seed and obstacles, same delta_DC and timeout, robust mode, no fault flag, and")
    L.append("plain: a hostile run's reference is not `--secure`, which costs no travel time within the")
    L.append("noise, docs/security.md),")
    L.append("run once per distinct world and kept in OUT/base/WORLD/; the ratio of the two, over the")
    L.append("agents that arrived in both (so an agent stuck in one run does not shorten its mean); the iterations")
    L.append("whose candidate was held back for want of an acknowledgement (`ack_missing`) and the")
    L.append("emergency commits (`emergency_commit`), from report.json's outcomes; why the run ended.")
    L.append("")
    L.append("| run | mix | collisions | with a dead agent | at goal | travel s | fault-free s | ratio | ack_missing | emergency | end |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    L.extend(rows)
    L.append("")
    L.append("Mix: world seed, dynamic obstacles, the faults' seed, delay dN ms, jitter jN ms, loss,")
    L.append("duplication, reordering, partitions IDS@T0-T1 (s), kills ID@KILL-RESTART (s), clock offsets")
    L.append("ID:MS, hostile.")
    L.append("")
    L.append(f"Totals over {done} of {runs} runs:")
    L.append("")
    if done:
        L.append(f"- collision-free, not counting collisions with a dead agent: {live_free} of {done} "
                 f"({live_total} events in all); target every run: {ok(live_free == done)}")
        L.append(f"- collision-free, counting them: {all_free} of {done} ({dead_total} events with a dead agent)")
        L.append(f"- agents at goal within the timeout: {at_goal} of {agents} ({pct:.1f}%); target >= 99%: "
                 f"{ok(pct >= 99.0)}")
        L.append(f"- runs that timed out: {timeouts}; runs whose agents were starved of CPU: {starved}")
        if ratios:
            L.append(f"- travel time against the fault-free run: mean ratio {sum(ratios) / len(ratios):.2f}, "
                     f"max {max(ratios):.2f}")
        L.append(f"- ack_missing {ack_total}, emergency commits {emerg_total} in all")
    print("\n".join(L))


def main(argv):
    try:
        if len(argv) >= 1 and argv[0] == "delta-dc":
            print(delta_dc_ms())
        elif len(argv) in (3, 4) and argv[0] == "list":
            runs = int(argv[2])
            cmd_list(int(argv[1]), runs, parse_only(argv[3], runs) if len(argv) == 4 else None)
        elif len(argv) == 5 and argv[0] == "doc":
            cmd_doc(int(argv[1]), int(argv[2]), argv[3], argv[4])
        else:
            print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
            return 2
    except ValueError as e:
        print(f"chaos.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
