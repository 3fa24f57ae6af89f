"""The kill and restart schedule of a run (--kill ID@T, --restart ID@T; docs/faults-design.md).

Pure functions: parse and check the events, put them in time order, and say when each is due
in wall time (epoch + t / rate). run() carries the schedule out with a clock given to it, so
that tests can drive it with a fake one."""
import re
from collections import namedtuple

EVENT = re.compile(r"^([0-9]+)@([0-9]+([.][0-9]+)?)$")

Event = namedtuple("Event", "t what id")  # t as written (simulation seconds), kill|restart, id


class ScheduleError(ValueError):
    """An event that is not ID@T, or names no agent of the scenario."""


def check_format(spec):
    """Raises ScheduleError unless `spec` is ID@T (T in simulation seconds)."""
    if not EVENT.match(spec):
        raise ScheduleError(f"'{spec}': expected ID@T (T in simulation seconds)")


def build(kills, restarts, agent_ids):
    """The events of --kill and --restart in time order (ties: the order of the text
    "T kill|restart ID", as `sort -g` put them); every id must be one of agent_ids."""
    events = []
    for what, specs in (("kill", kills), ("restart", restarts)):
        for spec in specs:
            check_format(spec)
            ident, t = spec.split("@")
            if ident not in agent_ids:
                raise ScheduleError(f"'{spec}': no agent {ident} in the scenario")
            events.append(Event(t, what, ident))
    return sorted(events, key=lambda e: (float(e.t), f"{e.t} {e.what} {e.id}"))


def due(epoch, t, rate):
    """The wall time (seconds since 1970) at which simulation time t comes."""
    return float(epoch) + float(t) / float(rate)


def run(events, epoch, rate, wait_until, do):
    """Carries the events out: for each, wait_until(wall time) (False when the run ended
    before it: the rest is dropped), then do(event). Returns the events done."""
    done = []
    for e in events:
        if not wait_until(due(epoch, e.t, rate)):
            break
        do(e)
        done.append(e)
    return done
