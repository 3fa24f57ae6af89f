"""`mader bench ARGS...`: builds the project and runs the planning benchmark, mader-bench, with
ARGS (every one is mader-bench's: `mader bench --help` prints mader-bench's flags;
docs/bench.md)."""
import os
import subprocess

from . import paths


def register(sub):
    # Every argument is mader-bench's (its --help too): this parser takes none of its own.
    p = sub.add_parser(
        "bench",
        help="the planning benchmark (mader-bench)",
        description=__doc__,
        prefix_chars="+",
        add_help=False,
    )
    p.add_argument("bench_args", nargs="*", metavar="ARGS", help="arguments of mader-bench")
    p.set_defaults(func=main)


def build():
    """launch-scripts/build.sh (configure once, incremental build); its exit code."""
    return subprocess.run(
        ["bash", os.path.join(paths.ROOT, "launch-scripts", "build.sh")], stdout=subprocess.DEVNULL
    ).returncode


def main(args):
    rc = build()
    if rc != 0:
        return rc
    bench = paths.program("mader-bench")
    os.execv(bench, [bench, *args.bench_args])
