"""`mader plots`: the figures of a run or a sweep (docs/plots.md). mader-plots writes the numbers
as JSON (and a run's run.mcap); draw.py draws them with Debian's python3-matplotlib.

  mader plots OUT              OUT/plots/{series.json,topview,separation,speed,compute}.png
                               and OUT/run.mcap, from OUT/run.jsonl
  mader plots --faults DIR     DIR/plots/faults_delay.{json,png}, from a faults sweep's folder
  mader plots --corridor DIR   DIR/plots/corridor_speed.json and corridor_speed_<cell>.png, from a
                               paper sweep's folder

Exits 0 when every figure was written, 1 when something could not be, 2 on a bad command line.
$MADER_PLOTS names another mader-plots."""
import os
import subprocess
import sys

from . import paths

PYTHON = "/usr/bin/python3"  # Debian's, with python3-matplotlib (not one that PATH may find first)
DRAW = os.path.join(os.path.dirname(os.path.abspath(__file__)), "draw.py")
# kind -> (mader-plots flag, the JSON it writes under DIR/plots)
KINDS = {
    "run": ([], "series.json"),
    "faults": (["--faults-sweep"], "faults_delay.json"),
    "corridor": (["--corridor-sweep"], "corridor_speed.json"),
}


def register(sub):
    p = sub.add_parser(
        "plots",
        help="the figures of a run or a sweep",
        description=__doc__,
    )
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("out", nargs="?", metavar="OUT", help="a run's folder")
    g.add_argument("--faults", metavar="DIR", help="a faults sweep's folder")
    g.add_argument("--corridor", metavar="DIR", help="a paper sweep's folder")
    p.set_defaults(func=main)


def main(args):
    kind, folder = next(
        (k, d)
        for k, d in (("faults", args.faults), ("corridor", args.corridor), ("run", args.out))
        if d
    )
    return draw(kind, folder)


def draw(kind, folder):
    """mader-plots then draw.py on `folder`; the exit code (0 when every figure was written)."""
    if not os.path.isdir(folder):
        print(f"mader plots: {folder} is not a folder", file=sys.stderr)
        return 1
    plots = os.environ.get("MADER_PLOTS") or paths.program("mader-plots")
    if not os.access(plots, os.X_OK):
        if not os.path.isfile(os.path.join(paths.BUILD, "CMakeCache.txt")):
            print(f"mader plots: no {plots} (build the project first)", file=sys.stderr)
            return 1
        r = subprocess.run(
            ["cmake", "--build", paths.BUILD, "--target", "mader-plots"], stdout=subprocess.DEVNULL
        )
        if r.returncode != 0:
            return 1
    if (
        subprocess.run([PYTHON, "-c", "import matplotlib"], stderr=subprocess.DEVNULL).returncode
        != 0
    ):
        print(
            f"mader plots: {PYTHON} has no matplotlib (apt-get install python3-matplotlib; "
            "launch-scripts/deps.sh)",
            file=sys.stderr,
        )
        return 1
    flag, json_name = KINDS[kind]
    rc = subprocess.run([plots, *flag, folder]).returncode
    if rc != 0:
        return rc
    out = os.path.join(folder, "plots")
    return subprocess.run([PYTHON, DRAW, kind, os.path.join(out, json_name), out]).returncode
