"""results/<sweep>.md and results/<sweep>.json: a sweep's tables from every done run in OUT.

The page says what made it: the commit (and whether the tree had uncommitted changes beside
results/), the date, the cores and the exact command; the JSON has the same and the rows, each
a mapping of column to figure (results.Value.raw)."""
import json
import os
import re
import subprocess
import time

from . import chaos, paths, results, securitycost

_RUN = re.compile(r"^run([1-9][0-9]*)$")


def git_state(root=None):
    """(commit, dirty): HEAD of the source tree and whether it has changes outside results/."""
    root = root or paths.ROOT

    def git(*a):
        p = subprocess.run(["git", "-C", root, *a], capture_output=True, text=True)
        return p.stdout.strip() if p.returncode == 0 else None
    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results")
    return commit or "unknown", bool(status)


def done_runs(plan, cell, tree):
    """The folders of the cell's done runs in OUT (every runI there, whatever --runs is) and how
    many of runs 1..K (K the cell's runs now) are not done."""
    from .sweep import Job, is_done
    base = os.path.join(plan.tree_dir(tree), cell.name)
    numbers = set()
    if os.path.isdir(base):
        numbers = {int(m.group(1)) for m in map(_RUN.match, os.listdir(base))
                   if m and os.path.isdir(os.path.join(base, m.group(0)))}
    k = cell.runs or plan.runs
    done, missing = [], 0
    for i in sorted(numbers | set(range(1, k + 1))):
        job = Job(cell, i, tree, os.path.join(base, f"run{i}"), cell.flags(i, plan.seed, plan.out))
        if is_done(job.dir, job.record()):
            done.append(job.dir)
        elif i <= k and i in numbers:
            missing += 1
    return done, missing


def _row(kind, label, dirs, missing, warn, plan, cell):
    if kind in results.COLUMNS:
        return results.row(kind, label, dirs, missing, warn)
    return securitycost.row(kind, label, dirs, missing, warn)


def _table_rows(plan, table, kind, warn):
    rows = []
    for cell in table.cells:
        for tree in plan.trees:
            dirs, missing = done_runs(plan, cell, tree)
            if not dirs:
                continue
            label = cell.name if len(plan.trees) == 1 else (
                f"{cell.name}-{'this' if tree == paths.ROOT else 'other'}")
            r = _row(kind, label, dirs, missing, warn, plan, cell)
            rows.append(r + [results.Value(x, x) for x in cell.extra])
    return rows


def _chaos(plan, lines, warn):
    from .sweep import is_done, Job
    gen, by_name = plan.sweep.generator, {c.name: c for c in plan.cells}

    def run_dir(name):
        return os.path.join(plan.out, name, "run1")

    def done(name):
        c = by_name.get(name)
        return c is not None and is_done(run_dir(name), Job(c, 1, paths.ROOT, run_dir(name),
                                                            c.flags(1, plan.seed, plan.out)).record())
    rows, tot = chaos.table(gen, plan.seed, plan.runs, chaos.report_reader(run_dir, done))
    lines += chaos.bounds_text(gen, plan.seed) + [""]
    lines += [results.md_header(chaos.COLUMNS)] + [results.md_row(r) for r in rows]
    lines += ["", chaos.MIX_LEGEND, ""] + chaos.totals_text(tot, plan.runs) + [""]
    return [{"title": "", "columns": chaos.COLUMNS,
             "rows": [dict(zip(chaos.COLUMNS, (v.raw for v in r))) for r in rows],
             "totals": chaos.totals_json(tot, plan.runs)}]


def _commands(plan):
    """One command per cell that has runs: the sweep with --only CELL, and the cell's flags."""
    out = os.path.relpath(plan.out, paths.ROOT)
    out = plan.out if out.startswith("..") else out
    rel = os.path.relpath(os.path.abspath(plan.sweep.path), paths.ROOT)
    f = plan.sweep.path if rel.startswith("..") else rel
    lines = []
    for c in plan.cells:
        if not any(done_runs(plan, c, t)[0] for t in plan.trees):
            continue
        flags = f" --runs {plan.runs}" if plan.sweep.generator is not None else ""
        if plan.sweep.generator is not None or any("{seed}" in a for a in c.args):
            flags += f" --seed {plan.seed}"  # the cells and flags depend on it
        if plan.other:
            flags += f" --other {plan.other}"
        lines.append(f"launcher/mader sweep {f}{flags} --out {out} --only {c.name}   "
                     f"# {c.program}: {' '.join(c.args)}")
    return lines


def page(plan, command, warn):
    """The page's lines and the JSON's tables."""
    commit, dirty = git_state()
    s = plan.sweep
    lines = [f"# {s.title}", "",
             f"Made by `{command}` at {commit}{' (with uncommitted changes)' if dirty else ''} "
             f"on {time.strftime('%Y-%m-%d', time.gmtime())} ({os.cpu_count()} cores), from the "
             f"runs in `{plan.out}`. Written by the launcher (docs/sweeps.md): edit "
             f"`{os.path.relpath(os.path.abspath(s.path), paths.ROOT)}`, not this page.", ""]
    if s.about:
        lines += [s.about.strip(), ""]
    tables = []
    if s.generator is not None:
        tables = _chaos(plan, lines, warn)
    for t in ([] if s.generator is not None else s.tables):
        if t.title:
            lines += [f"## {t.title}", ""]
        if t.about:
            lines += [t.about.strip(), ""]
        for kind in t.kinds:
            cols = t.columns(kind)
            rows = _table_rows(plan, t, kind, warn)
            if rows:
                lines += [results.md_header(cols)] + [results.md_row(r) for r in rows] + [""]
            else:
                lines += ["(no runs yet)", ""]
            tables.append({"title": t.title, "kind": kind, "columns": cols,
                           "rows": [dict(zip(cols, (v.raw for v in r))) for r in rows]})
        if t.notes:
            lines += [t.notes.strip(), ""]
    if s.notes:
        lines += [s.notes.strip(), ""]
    cmds = _commands(plan)
    if cmds:
        lines += ["Commands (one per cell; `{run}` is the run number, `{seed}` the sweep's seed "
                  "+ run - 1):", "", "```"] + cmds + ["```", ""]
    meta = {"sweep": s.name, "title": s.title, "command": command, "commit": commit,
            "dirty": dirty, "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
            "cores": os.cpu_count(), "out": plan.out, "runs": plan.runs, "seed": plan.seed}
    return lines, dict(meta, tables=tables)


def write(plan, dest, command, say):
    """Writes DEST/<sweep>.md and .json; their paths."""
    lines, js = page(plan, command, say)
    os.makedirs(dest, exist_ok=True)
    md_path = os.path.join(dest, plan.sweep.name + ".md")
    js_path = os.path.join(dest, plan.sweep.name + ".json")
    for p, text in ((md_path, "\n".join(lines).rstrip() + "\n"),
                    (js_path, json.dumps(js, indent=1) + "\n")):
        with open(p + ".tmp", "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(p + ".tmp", p)
    return md_path, js_path
