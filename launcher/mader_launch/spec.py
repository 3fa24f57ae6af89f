"""The pure pieces of a run's command lines: the inter-agent fault spec from the simple flags,
RMADER's delta_DC default, the start-up time and the clock offsets (docs/faults.md)."""


def fault_spec(delay_ms="0", jitter_ms="0", loss="0", dup="0", reorder="0", fault=""):
    """The simple options first (those > 0, as written), then --fault's items."""
    items = []
    for value, item in (
        (delay_ms, f"delay={delay_ms}ms"),
        (jitter_ms, f"jitter=uniform:{jitter_ms}ms"),
        (loss, f"loss={loss}"),
        (dup, f"dup={dup}"),
        (reorder, f"reorder={reorder}"),
    ):
        if float(value) > 0:
            items.append(item)
    if fault:
        items.append(fault)
    return ",".join(items)


def delta_dc_ms(delay_ms):
    """RMADER's choice: delta_DC = delay + 75 ms."""
    return "%g" % (float(delay_ms) + 75)


def startup_s(agents, netns):
    """Seconds from the launch to simulation time 0: every process up (namespaces take a moment
    more to set up)."""
    return 1.5 + 0.15 * agents + ((1.0 + 0.1 * agents) if netns else 0)


def epoch(now, agents, netns):
    """Simulation time 0 in wall time, as the programs take it (--epoch)."""
    return "%.6f" % (now + float("%.3f" % startup_s(agents, netns)))


def clock_offset_s(ms):
    """--clock-offset-ms ID=MS as the agent's --clock-offset (seconds)."""
    return "%.6f" % (float(ms) / 1000)
