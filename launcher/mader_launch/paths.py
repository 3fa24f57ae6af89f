"""Where things are: the source tree, the build tree and the programs built into it."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("MADER_BUILD_DIR", os.path.join(ROOT, "build"))
SCENARIOS = os.path.join(ROOT, "launch-scripts", "scenarios")
SWEEPS = os.path.join(ROOT, "launcher", "sweeps")
RESULTS = os.path.join(ROOT, "results")

# Each program and the build folder it is built into.
_PROGRAM_DIRS = {
    "mader-agent": "agent", "mader-map-audit": "agent", "mader-goal": "agent",
    "mader-bench": "bench",
    "mader-hostile": "broker-free", "mader-netq": "broker-free", "mader-rtt": "broker-free",
    "mader-monitor": "monitor", "mader-plots": "monitor", "mader-replay": "monitor",
    "mader-obstacles": "obstacles",
    "mader-scenario": "scenario",
}


def program(name):
    """The path of a built program, by name (KeyError for a name that is not one of ours)."""
    return os.path.join(BUILD, _PROGRAM_DIRS[name], name)
