"""`mader bench ARGS...`: builds the project and runs the planning benchmark, mader-bench, with
ARGS (`mader bench --help` is the launcher's; `mader bench -- --help` is mader-bench's;
docs/bench.md)."""
import argparse
import os
import subprocess

from . import paths


def register(sub):
    p = sub.add_parser("bench", help="the planning benchmark (mader-bench)", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("bench_args", nargs=argparse.REMAINDER, metavar="ARGS",
                   help="arguments of mader-bench")
    p.set_defaults(func=main)


def build():
    """launch-scripts/build.sh (configure once, incremental build); its exit code."""
    return subprocess.run(["bash", os.path.join(paths.ROOT, "launch-scripts", "build.sh")],
                          stdout=subprocess.DEVNULL).returncode


def main(args):
    rc = build()
    if rc != 0:
        return rc
    argv = args.bench_args[1:] if args.bench_args[:1] == ["--"] else args.bench_args
    bench = paths.program("mader-bench")
    os.execv(bench, [bench, *argv])
