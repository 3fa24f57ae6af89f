"""`mader sweep FILE`: the runs of a sweep file's cells, resumable, and its results page.

  mader sweep FILE [--runs K] [--out DIR] [--only CELL,...] [--list] [--seed S]
                   [--other DIR] [--results DIR] [--no-build]

FILE is a sweep file or the name of one in launcher/sweeps/ (docs/sweeps.md). Run i of cell C
goes to OUT/C/runI/ (its log beside it, OUT/C/runI.log). A run is done, and is not run again,
iff its folder has its result (report.json) and a run.json recording exactly the flags it
would be run with now: a changed cell is run again, and so is an interrupted run (run.json is
written once a run is over). Then results/<sweep>.md and .json are written from every done run
of every cell in OUT."""
import argparse
import fnmatch
import json
import os
import resource
import signal
import subprocess
import sys
import time

from . import paths, report, results, sweepfile, writer


class UsageError(Exception):
    """Bad usage: one line saying what is wrong (exit 2)."""


def register(subparsers):
    p = subparsers.add_parser(
        "sweep", help="run a sweep file's cells (resumable) and write its results page",
        description=__doc__.split("\n\n")[0].splitlines()[0] + " Format: docs/sweeps.md.")
    p.add_argument("file", metavar="FILE",
                   help="a sweep file, or the name of one in launcher/sweeps/ (faults, chaos, ...)")
    p.add_argument("--runs", metavar="K", help="runs per cell (default: the file's runs; "
                   "chaos: the number of mixes)")
    p.add_argument("--out", metavar="DIR", help="where the runs go (default out/SWEEP)")
    p.add_argument("--only", metavar="CELL,...",
                   help="run only these cells (names or shell patterns, --list prints them); "
                   "the results page still covers every cell with runs in OUT")
    p.add_argument("--list", action="store_true",
                   help="print the cells and their flags, and run nothing")
    p.add_argument("--seed", metavar="S", help="the sweep's seed: {seed} is S + run - 1 "
                   "(default: the file's seed, else 1); chaos: the generator's seed")
    p.add_argument("--other", metavar="DIR",
                   help="the other checkout, built, of a sweep of two trees (compare)")
    p.add_argument("--results", metavar="DIR",
                   help=f"where the results page goes (default {os.path.relpath(paths.RESULTS, paths.ROOT)}/)")
    p.add_argument("--no-build", action="store_true",
                   help="do not build before running (launch-scripts/build.sh otherwise)")
    p.set_defaults(func=main)


def _positive(text, flag, minimum):
    if text is None:
        return None
    if not text.isdigit() or int(text) < minimum or len(text) > 9:
        raise UsageError(f"{flag} must be an integer >= {minimum}, not '{text}'")
    return int(text)


class Job:
    """One run: a cell, its run number, the tree it runs in, its folder and flags."""

    def __init__(self, cell, run, tree, run_dir, flags):
        self.cell, self.run, self.tree, self.dir, self.flags = cell, run, tree, run_dir, flags

    def record(self):
        """What run.json must say for the run to count as done: the flags (and the tree, when
        it is another checkout)."""
        r = {"program": self.cell.program, "args": self.flags}
        if self.tree != paths.ROOT:
            r["tree"] = self.tree
        return r


# ---------------------------------------------------------------- the resume rule

RESULT_FILE = "report.json"


def is_done(run_dir, record):
    """The one rule: a run is done iff its folder has report.json and a run.json whose record
    is exactly `record` (the flags it would be run with now)."""
    if not os.path.isfile(os.path.join(run_dir, RESULT_FILE)):
        return False
    try:
        with open(os.path.join(run_dir, "run.json"), encoding="utf-8") as f:
            got = json.load(f)
    except (OSError, ValueError):
        return False
    return isinstance(got, dict) and got.get("record") == record


def mark_done(run_dir, record, info):
    """Writes run.json once a run is over (its record, and what happened: not compared)."""
    with open(os.path.join(run_dir, "run.json.tmp"), "w", encoding="utf-8") as f:
        json.dump({"record": record, **info}, f, indent=1)
    os.replace(os.path.join(run_dir, "run.json.tmp"), os.path.join(run_dir, "run.json"))


# ---------------------------------------------------------------- running

_child = None


def launch_run(args, out_dir, log_path, tree=None):
    """The one way a swap is run: `bash launch-scripts/swap.sh ARGS --out DIR` in the tree
    (default this checkout), its output to log_path; the exit code. On an interrupt the swap is
    stopped (swap.sh's trap stops its processes) and KeyboardInterrupt goes on."""
    tree = tree or paths.ROOT
    cmd = ["bash", os.path.join(tree, "launch-scripts", "swap.sh"), *args, "--out", out_dir]
    return _run_child(cmd, log_path, cwd=tree)


def _run_child(cmd, log_path, cwd, env=None):
    global _child
    with open(log_path, "w", encoding="utf-8") as log:
        _child = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=cwd, env=env)
        try:
            return _child.wait()
        except KeyboardInterrupt:
            _child.send_signal(signal.SIGTERM)
            _child.wait()
            raise
        finally:
            _child = None


def _end_line(log_path):
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("end:"):
                    return line.strip()
    except OSError:
        pass
    return "no end line"


def _finished_report(run_dir):
    """The run's report when the run finished (not interrupted), else None."""
    try:
        r = report.load(os.path.join(run_dir, RESULT_FILE))
    except report.ReportError:
        return None
    return None if r.get("end_reason") == "interrupted" else r


def run_job(job, say):
    """Runs one job and marks it done when it left its result; False when it did not."""
    import shutil
    shutil.rmtree(job.dir, ignore_errors=True)
    os.makedirs(job.dir)
    log = job.dir + ".log"
    t0, c0 = time.time(), resource.getrusage(resource.RUSAGE_CHILDREN)
    if job.cell.program == "rtt":
        from . import securitycost
        rc = securitycost.run_rtt(job.flags, job.dir, log)
    else:
        rc = launch_run(job.flags, job.dir, log, tree=job.tree)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    if rc < 0 or rc >= 128:
        say(f"{job.cell.name} run {job.run}: stopped (exit {rc}); it is run again next time")
        return False
    r = _finished_report(job.dir) if job.cell.program == "swap" else (
        {} if os.path.isfile(os.path.join(job.dir, RESULT_FILE)) else None)
    if r is None:
        say(f"{job.cell.name} run {job.run}: FAILED, no report (exit {rc}; see {log})")
        return False
    mark_done(job.dir, job.record(), {"exit": rc, "seconds": round(time.time() - t0, 1),
                                      "cpu_s": round(cpu, 2), "date": time.strftime(
                                          "%Y-%m-%d %H:%M:%S UTC", time.gmtime())})
    state = "ok" if rc == 0 else "FAILED"
    starved = " (starved)" if r.get("starved") else ""
    say(f"{job.cell.name}{'' if job.tree == paths.ROOT else ' (other)'} run {job.run}: "
        f"{state}{starved} ({_end_line(log)})")
    return True


# ---------------------------------------------------------------- the plan

class Plan:
    """A sweep with its command-line choices: the cells, their jobs and where they go."""

    def __init__(self, sweep, runs, seed, out, other):
        self.sweep, self.runs, self.seed, self.out = sweep, runs, seed, out
        self.other = other
        self.cells = sweep.cells(runs, seed)
        self.trees = [other if t == "other" else paths.ROOT for t in sweep.trees]

    def tree_dir(self, tree):
        if len(self.trees) == 1:
            return self.out
        return os.path.join(self.out, "this" if tree == paths.ROOT else "other")

    def jobs(self, cell, tree):
        n = cell.runs or self.runs
        return [Job(cell, i, tree, os.path.join(self.tree_dir(tree), cell.name, f"run{i}"),
                    cell.flags(i, self.seed, self.out)) for i in range(1, n + 1)]

    def all_jobs(self, cells):
        """The jobs of the cells in running order: cell by cell, run by run, the trees of a
        run side by side (so both trees see the same machine)."""
        for cell in cells:
            per_tree = [self.jobs(cell, t) for t in self.trees]
            for runs in zip(*per_tree):
                yield from runs

    def select(self, only):
        """The cells to run: --only's names or patterns (UsageError for one that matches no
        cell), with the cells they need; all cells without --only."""
        if not only:
            return list(self.cells)
        by_name = {c.name: c for c in self.cells}
        want = set()
        for pattern in only.split(","):
            hits = [n for n in by_name if fnmatch.fnmatchcase(n, pattern)]
            if not hits:
                raise UsageError(f"--only: no cell '{pattern}' in {self.sweep.name} "
                                 "(--list prints them)")
            want.update(hits)
        for n in list(want):
            want.update(by_name[n].needs)
        return [c for c in self.cells if c.name in want]


def _list(plan, cells):
    if plan.sweep.generator is not None:
        print(f"delta_DC {plan.sweep.generator.delta_dc_ms()} ms for every run")
        gen = plan.sweep.generator
    for c in cells:
        text = " ".join(c.args)
        if c.name.startswith("mix") and plan.sweep.generator is not None:
            from . import chaos
            m = gen.draw(plan.seed, int(c.name[3:]))
            print(f"{c.name} [{chaos.world_cell(m)}] {chaos.mix_text(m)}: {text}")
        else:
            print(f"{c.name}: {text}")


def _build(say):
    say("mader sweep: building (launch-scripts/build.sh)")
    rc = subprocess.run(["bash", os.path.join(paths.ROOT, "launch-scripts", "build.sh")],
                        stdout=subprocess.DEVNULL).returncode
    if rc:
        raise UsageError(f"the build failed (exit {rc}): bash launch-scripts/build.sh")


def _write_files(plan):
    for rel, text in plan.sweep.files.items():
        p = os.path.join(plan.out, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        if not os.path.exists(p) or open(p, encoding="utf-8").read() != text:
            with open(p, "w", encoding="utf-8") as f:
                f.write(text)


def _on_term(signum, frame):
    raise KeyboardInterrupt


def execute(plan, cells, args, say):
    """Runs what is not done; the count of runs left without a result."""
    todo = [j for j in plan.all_jobs(cells) if not is_done(j.dir, j.record())]
    done_before = sum(1 for _ in plan.all_jobs(cells)) - len(todo)
    if done_before:
        say(f"mader sweep: {done_before} runs done before, {len(todo)} to run")
    if not todo:
        return 0
    if not args.no_build:
        _build(say)
    _write_files(plan)
    failed = 0
    for job in todo:
        failed += not run_job(job, say)
    return failed


def main(args):
    say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    try:
        return _main(args, say)
    except (UsageError, sweepfile.SweepFileError) as e:
        print(f"mader sweep: {e}", file=sys.stderr)
        return 2


def _main(args, say):
    path = sweepfile.resolve(args.file, paths.SWEEPS)
    sweep = sweepfile.load(path)
    runs = _positive(args.runs, "--runs", 1) or sweep.runs
    seed = _positive(args.seed, "--seed", 0)
    seed = sweep.seed if seed is None else seed
    other = None
    if "other" in sweep.trees and not args.list:
        if not args.other:
            raise UsageError(f"{sweep.name} compares two checkouts: --other DIR is required")
        other = os.path.abspath(args.other)
        if not os.access(os.path.join(other, "build", "agent", "mader-agent"), os.X_OK):
            raise UsageError(f"--other {args.other}: not a built checkout (no build/agent/mader-agent)")
    elif args.other:
        raise UsageError(f"--other: {sweep.name} runs in one checkout")
    out = os.path.abspath(args.out or os.path.join(paths.ROOT, "out", sweep.name))
    plan = Plan(sweep, runs, seed, out, other)
    cells = plan.select(args.only)
    if args.list:
        _list(plan, cells)
        return 0
    os.makedirs(out, exist_ok=True)
    signal.signal(signal.SIGTERM, _on_term)
    failed = execute(plan, cells, args, say)
    if sweep.plots:
        _plots(sweep, out, say)
    dest = os.path.abspath(args.results or paths.RESULTS)
    md, js = writer.write(plan, dest, command_line(args, path), say)
    say(f"wrote {_shown(md)} and {_shown(js)}")
    if failed:
        say(f"mader sweep: {failed} runs left no report (run again to retry them)")
    return 1 if failed else 0


def _shown(path):
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def command_line(args, path):
    """The command that makes this page again (the flags given, the file as a path from the
    source tree where it is in it)."""
    import shlex
    rel = os.path.relpath(os.path.abspath(path), paths.ROOT)
    words = ["launcher/mader", "sweep", path if rel.startswith("..") else rel]
    for flag in ("runs", "seed", "out", "only", "other"):
        v = getattr(args, flag)
        if v is not None:
            words += [f"--{flag}", v]
    return shlex.join(words)


def _plots(sweep, out, say):
    """The sweep's figures: `mader plots FLAGS OUT` (docs/plots.md), when OUT has
    files that match the file's pattern (runs of the cells the figures are of)."""
    import glob
    if not glob.glob(os.path.join(out, sweep.plots["when"])):
        return
    rc = subprocess.run([sys.executable, os.path.join(paths.ROOT, "launcher", "mader"), "plots",
                         *sweep.plots["flags"], out], stdout=sys.stderr).returncode
    if rc:
        say(f"mader sweep: the figures failed (mader plots exit {rc})")
