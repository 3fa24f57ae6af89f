"""The default rate (docs/runtime.md, "The default rate") and the check of a given one.

At rate r an agent asks for about r / 0.08 iterations per wall second, so the CPU the swarm
wants grows as agents x rate. The rule halves the rate from 1 until agents x rate <= 4 per core
(2 per core with dynamic obstacles, whose iterations cost several times more), and stops at
1/64."""
import re

NUMBER = re.compile(r"^[0-9]+([.][0-9]+)?$")  # a non-negative decimal, as the flags take it
LOWEST = 1 / 64


def rate_rule(cores, agents, dynamic):
    """(rate as printed, why) for `agents` agents among `dynamic` dynamic obstacles on `cores`."""
    per = 2 if dynamic > 0 else 4
    r = 1.0
    while agents * r > per * cores and r > LOWEST:
        r /= 2
    among = f" among {dynamic} dynamic obstacles" if dynamic > 0 else ""
    why = f"{agents} agents{among} on {cores} cores: agents x rate <= {per} per core"
    if agents * r > per * cores:
        why += " not reached at the lowest rate, 1/64"
    return "%g" % r, why


def valid_rate(text):
    """Whether a --rate value is a number in (0, 100]."""
    return bool(NUMBER.match(text)) and 0 < float(text) <= 100
