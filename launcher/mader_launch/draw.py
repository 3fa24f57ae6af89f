#!/usr/bin/python3
"""Draws the figures of a run or a sweep (docs/plots.md) from the JSON that mader-plots writes.

Every number comes from that JSON (the C++ side); this file only draws. `mader plots` runs it
with Debian's /usr/bin/python3 and python3-matplotlib (launch-scripts/deps.sh installs it):

  draw.py run SERIES_JSON OUTDIR      -> topview.png, separation.png, speed.png, compute.png
  draw.py faults FAULTS_JSON OUTDIR   -> faults_delay.png
  draw.py corridor CORRIDOR_JSON OUTDIR -> corridor_speed_<cell>.png, one per cell
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

LEGEND_MAX = 10  # agents named in a legend at most


def nums(values):
    """JSON numbers with null as NaN."""
    return [math.nan if v is None else v for v in values]


def agent_colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"draw.py: {path}")


def shade_events(ax, events):
    for k, e in enumerate(events):
        if e.get("start") is None or e.get("end") is None:
            continue
        ax.axvspan(
            e["start"],
            max(e["end"], e["start"]),
            color="red",
            alpha=0.15,
            lw=0,
            label="collision event" if k == 0 else None,
        )


def finish(fig, ax, path, xlabel, ylabel, title, **legend):
    """The axes' labels, title, grid and legend; the figure saved to path."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(**legend)
    save(fig, path)


def run_context(series):
    """(t, agents, their colours, the run's name, its collision events) of a run's series."""
    agents = series["agents"]
    return (
        nums(series["t"]),
        agents,
        agent_colors(len(agents)),
        series.get("run", {}).get("name", ""),
        series.get("events", []),
    )


def draw_run(series, outdir):
    for draw in (draw_topview, draw_separation, draw_speed, draw_compute):
        draw(series, outdir)


def draw_topview(series, outdir):
    """Top view: flown paths, the dynamic obstacles' true paths, static boxes."""
    t, agents, colors, name, events = run_context(series)
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    for o in series["static_obstacles"]:
        (x,), (y,) = o["p"][0], o["p"][1]
        hx, hy = o["half_extent"][0], o["half_extent"][1]
        ax.add_patch(Rectangle((x - hx, y - hy), 2 * hx, 2 * hy, color="0.55", alpha=0.6, lw=0))
    for k, o in enumerate(series["dynamic_obstacles"]):
        ax.plot(
            nums(o["p"][0]),
            nums(o["p"][1]),
            color="tab:red",
            lw=0.8,
            alpha=0.6,
            label="dynamic obstacles (true path)" if k == 0 else None,
        )
    for i, a in enumerate(agents):
        x, y = nums(a["p"][0]), nums(a["p"][1])
        label = f"agent {a['id']}" if i < LEGEND_MAX else None
        ax.plot(x, y, color=colors[i], lw=1.4, label=label)
        ax.plot(a["start"][0], a["start"][1], "o", color=colors[i], ms=5)
        ax.plot(a["goal"][0], a["goal"][1], "x", color=colors[i], ms=7)
        hx, hy = a["half_extent"][0], a["half_extent"][1]
        ax.add_patch(
            Rectangle((x[-1] - hx, y[-1] - hy), 2 * hx, 2 * hy, fill=False, ec=colors[i], lw=0.8)
        )
    if series["static_obstacles"]:
        ax.plot([], [], "s", color="0.55", alpha=0.6, label="static boxes")
    ax.set_aspect("equal", adjustable="datalim")
    finish(
        fig,
        ax,
        os.path.join(outdir, "topview.png"),
        "x (m)",
        "y (m)",
        f"{name}: flown paths, top view (o start, x goal, box at the end)",
        fontsize=7,
        loc="best",
    )


def draw_separation(series, outdir):
    """Minimum separation over time, with the collision line."""
    t, agents, colors, name, events = run_context(series)
    sep = series["separation"]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    shown = []
    for key, label, color in (
        ("agent_agent", "agent-agent", "tab:blue"),
        ("agent_dynamic", "agent-dynamic obstacle", "tab:red"),
        ("agent_static", "agent-static obstacle", "0.4"),
    ):
        v = nums(sep[key])
        if all(math.isnan(x) for x in v):
            continue
        ax.plot(t, v, color=color, lw=1.2, label=label)
        shown += [x for x in v if not math.isnan(x)]
    ax.axhline(1.0, color="k", ls="--", lw=1, label="collision line (boxes touch)")
    shade_events(ax, events)
    top = min(max(shown + [2.0]) * 1.05, 6.0)
    ax.set_ylim(0, top)
    events_n = series.get("collision_events", 0)
    finish(
        fig,
        ax,
        os.path.join(outdir, "separation.png"),
        "simulation time (s)",
        "min box ratio max_k |Δ_k| / (h_a,k + h_b,k)",
        f"{name}: minimum separation ({events_n} collision events; clipped at {top:.1f})",
        fontsize=8,
        loc="upper right",
    )


def draw_speed(series, outdir):
    """Speed against v_max: the norm, and each axis against its own limit."""
    t, agents, colors, name, events = run_context(series)
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for i, a in enumerate(agents):
        vx, vy, vz = (nums(c) for c in a["v"])
        norm = [math.sqrt(p * p + q * q + r * r) for p, q, r in zip(vx, vy, vz)]
        label = f"agent {a['id']}" if i < LEGEND_MAX else None
        axes[0].plot(t, norm, color=colors[i], lw=1, label=label)
        for k, comp in enumerate((vx, vy, vz)):
            axes[k + 1].plot(t, [abs(x) for x in comp], color=colors[i], lw=1)
    vmaxes = sorted({tuple(a["v_max"]) for a in agents})
    for n, vm in enumerate(vmaxes):
        axes[0].axhline(
            math.sqrt(sum(x * x for x in vm)),
            color="k",
            ls=":",
            lw=1,
            label="|v_max| (all axes at their limit)" if n == 0 else None,
        )
        for k in range(3):
            axes[k + 1].axhline(vm[k], color="k", ls="--", lw=1, label="v_max" if n == 0 else None)
    for k, lab in enumerate(("‖v‖ (m/s)", "|v_x| (m/s)", "|v_y| (m/s)", "|v_z| (m/s)")):
        axes[k].set_ylabel(lab)
        axes[k].grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right", ncol=2)
    axes[1].legend(fontsize=7, loc="upper right")
    axes[0].set_title(f"{name}: flown speed; v_max is per axis")
    axes[-1].set_xlabel("simulation time (s)")
    save(fig, os.path.join(outdir, "speed.png"))


def draw_compute(series, outdir):
    """Compute per iteration, with the budget."""
    t, agents, colors, name, events = run_context(series)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ids = [a["id"] for a in agents]
    for c in series["compute"]:
        i = ids.index(c["id"]) if c["id"] in ids else 0
        ct, total = nums(c["t"]), nums(c["total_ms"])
        label = f"agent {c['id']}" if i < LEGEND_MAX else None
        ax.plot(ct, total, ".", color=colors[i], ms=3, label=label)
        bad = [(x, y) for x, y, o in zip(ct, total, c["outcome"]) if o != "committed"]
        if bad:
            ax.plot([b[0] for b in bad], [b[1] for b in bad], "x", color=colors[i], ms=5)
    budgets = [b for c in series["compute"] for b in nums(c["budget_ms"]) if not math.isnan(b)]
    if budgets:
        for k, b in enumerate(sorted(set(budgets))):
            ax.axhline(b, color="k", ls="--", lw=1, label="budget δt / rate" if k == 0 else None)
    ax.plot([], [], "x", color="k", label="not committed")
    finish(
        fig,
        ax,
        os.path.join(outdir, "compute.png"),
        "simulation time (s)",
        "total_ms (wall ms per iteration)",
        f"{name}: compute per iteration",
        fontsize=7,
        loc="upper right",
        ncol=2,
    )


def draw_faults(data, outdir):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    delays = [c["delay_ms"] for c in data["cells"]]
    styles = (("mader", "tab:orange", "s--", (4, -12)), ("robust", "tab:blue", "o-", (4, 5)))
    for mode, color, style, offset in styles:
        cells = [c for c in data["cells"] if c["mode"] == mode]
        if not cells:
            continue
        x = [c["delay_ms"] for c in cells]
        y = [c["collision_free_percent"] for c in cells]
        ax.plot(
            x,
            y,
            style,
            color=color,
            mfc="none" if mode == "mader" else color,
            ms=11 if mode == "mader" else 6,
            label=f"{mode} mode",
        )
        for c in cells:
            ax.annotate(
                f"{c['collision_free_runs']}/{c['runs']}",
                (c["delay_ms"], c["collision_free_percent"]),
                textcoords="offset points",
                xytext=offset,
                fontsize=7,
                color=color,
            )
    ax.set_xlim(min(delays) - 25, max(delays) + 25)
    ax.set_ylim(-5, 108)
    ax.set_xlabel("delay on the messages between agents (ms)")
    ax.set_ylabel("collision-free runs (%)")
    ax.set_title("Collision-free runs against delay (faults sweep: 10 agents, circle of 10 m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    save(fig, os.path.join(outdir, "faults_delay.png"))


def draw_corridor(data, outdir):
    for cell in data["cells"]:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        for r in cell["runs"]:
            axes[0].plot(nums(r["x"]), nums(r["vx"]), lw=1, label=r["run"])
            axes[1].plot(nums(r["t"]), nums(r["vx"]), lw=1, label=r["run"])
        vmax = cell.get("v_max")
        for ax, xl in zip(axes, ("x (m)", "simulation time (s)")):
            if vmax:
                ax.axhline(vmax[0], color="k", ls="--", lw=1, label="v_max,x")
            ax.set_xlabel(xl)
            ax.set_ylabel("v_x (m/s)")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7, loc="lower right")
        fig.suptitle(
            f"{cell['label']}: speed profile along the corridor "
            f"({cell['obstacles']} obstacles, {cell['basis']})"
        )
        save(fig, os.path.join(outdir, f"corridor_speed_{cell['label']}.png"))


def main(argv):
    if len(argv) != 4 or argv[1] not in ("run", "faults", "corridor"):
        print(__doc__, file=sys.stderr)
        return 2
    kind, src, outdir = argv[1], argv[2], argv[3]
    try:
        with open(src, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        print(f"draw.py: {src}: {e}", file=sys.stderr)
        return 1
    if "error" in data:
        print(f"draw.py: {src}: {data['error']}", file=sys.stderr)
        return 1
    os.makedirs(outdir, exist_ok=True)
    try:
        {"run": draw_run, "faults": draw_faults, "corridor": draw_corridor}[kind](data, outdir)
    except (KeyError, TypeError, ValueError, IndexError) as e:
        print(f"draw.py: {src}: not a {kind} series ({type(e).__name__}: {e})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
