"""A sweep file (launcher/sweeps/*.yaml; the format is docs/sweeps.md), read and checked once.

load(path) gives a Sweep or raises SweepFileError, whose message names the file and the key
that is wrong. Sweep.cells(runs, seed, out) gives the cells with their flags per run."""
import os
import re
import shlex

import yaml

from . import chaos, results

_PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
# Filled per run: the run number, the run's seed (the sweep's seed + run - 1), the output folder.
RUN_PLACEHOLDERS = ("run", "seed", "out")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")
PROGRAMS = ("swap", "rtt")
TOP_KEYS = ("sweep", "title", "about", "runs", "seed", "vars", "files", "trees", "tables",
            "columns", "cells", "generator", "plots", "notes")
TABLE_KEYS = ("title", "columns", "extra_columns", "about", "notes", "cells")
CELL_KEYS = ("name", "args", "extra", "program", "needs")
TABLE_KINDS = results.KINDS + ("rtt", "cost-swap")


class SweepFileError(Exception):
    """A sweep file that cannot be read or is wrong (the message names the key)."""


class Cell:
    """One cell: a name, the flags of its runs (with placeholders), what it runs."""

    def __init__(self, name, args, program="swap", extra=(), needs=(), runs=None):
        self.name, self.args, self.program = name, list(args), program
        self.extra, self.needs = list(extra), list(needs)
        self.runs = runs  # None: the sweep's runs; a generator's cells have one run each

    def flags(self, run, seed, out):
        """The flags of run `run` (1-based): {run}, {seed} (seed + run - 1) and {out} filled."""
        values = {"run": str(run), "seed": str(seed + run - 1), "out": out}
        return [_PLACEHOLDER.sub(lambda m: values[m.group(1)], a) for a in self.args]


class Table:
    def __init__(self, title, kinds, extra_columns, about, notes, cells):
        """kinds: the kinds of columns (results.KINDS ...); one table of the same rows each."""
        self.title, self.kinds, self.extra_columns = title, list(kinds), list(extra_columns)
        self.about, self.notes, self.cells = about, notes, cells

    def columns(self, kind):
        base = chaos.COLUMNS if kind == "chaos" else _kind_columns(kind)
        return base + self.extra_columns


def _kind_columns(kind):
    if kind in results.COLUMNS:
        return list(results.COLUMNS[kind])
    from . import securitycost
    return list(securitycost.COLUMNS[kind])


class Sweep:
    def __init__(self, path, data):
        self.path = path
        self.name = data["sweep"]
        self.title = data.get("title", self.name)
        self.about = data.get("about", "")
        self.notes = data.get("notes", "")
        self.runs = data.get("runs", 1)
        self.seed = data.get("seed", 1)
        self.files = data.get("files", {})
        self.trees = data.get("trees", ["this"])
        self.plots = data.get("plots")
        self.generator = data.get("generator")
        self.tables = data["tables"]

    def cells(self, runs, seed):
        """Every cell of the sweep, in order (a chaos sweep's drawn for its seed and runs)."""
        if self.generator is not None:
            return [Cell(name, args, needs=needs, runs=1)
                    for name, args, needs in self.generator.cells(seed, runs)]
        return [c for t in self.tables for c in t.cells]


def _fail(path, key, message):
    raise SweepFileError(f"{path}: {key}: {message}")


def _string(path, key, x, allow_empty=False):
    if not isinstance(x, str) or (not allow_empty and not x.strip()):
        _fail(path, key, "must be a non-empty string")
    return x


def _int(path, key, x, minimum):
    if isinstance(x, bool) or not isinstance(x, int) or x < minimum:
        _fail(path, key, f"must be an integer >= {minimum}, not {x!r}")
    return x


def _words(path, key, x):
    """Flags: a string (split as the shell does) or a list of strings."""
    if isinstance(x, str):
        try:
            return shlex.split(x)
        except ValueError as e:
            _fail(path, key, f"cannot split the flags: {e}")
    if isinstance(x, list) and all(isinstance(w, (str, int, float)) for w in x):
        return [str(w) for w in x]
    _fail(path, key, "must be a string of flags or a list of them")


def _expand(path, key, words, variables):
    """The words with the file's vars filled in; a placeholder that is neither a var nor one of
    RUN_PLACEHOLDERS is an error."""
    out = []
    for w in words:
        for m in _PLACEHOLDER.finditer(w):
            if m.group(1) not in variables and m.group(1) not in RUN_PLACEHOLDERS:
                _fail(path, key, f"unknown placeholder {{{m.group(1)}}} (vars: "
                      f"{', '.join(sorted(variables)) or 'none'}; and {', '.join(RUN_PLACEHOLDERS)})")
        if _PLACEHOLDER.fullmatch(w) and w[1:-1] in variables:
            out += variables[w[1:-1]]  # a var standing alone is its words
        else:
            out.append(_PLACEHOLDER.sub(
                lambda m: " ".join(variables[m.group(1)]) if m.group(1) in variables
                else m.group(0), w))
    return out


def _cell(path, key, c, variables, n_extra):
    if not isinstance(c, dict):
        _fail(path, key, "a cell must be a mapping with name and args")
    for k in c:
        if k not in CELL_KEYS:
            _fail(path, f"{key}.{k}", f"unknown key (known: {', '.join(CELL_KEYS)})")
    name = _string(path, f"{key}.name", c.get("name"))
    if not _NAME.match(name):
        _fail(path, f"{key}.name", f"'{name}': letters, digits and _ . + - only")
    key = f"{key} ({name})"
    program = c.get("program", "swap")
    if program not in PROGRAMS:
        _fail(path, f"{key}.program", f"must be one of {', '.join(PROGRAMS)}, not {program!r}")
    if "args" not in c:
        _fail(path, f"{key}.args", "missing")
    args = _expand(path, f"{key}.args", _words(path, f"{key}.args", c["args"]), variables)
    if program == "rtt":
        from . import securitycost
        try:
            securitycost.parse_flags(args)
        except ValueError as e:
            _fail(path, f"{key}.args", str(e))
    extra = c.get("extra", [])
    if not isinstance(extra, list) or len(extra) != n_extra:
        _fail(path, f"{key}.extra", f"must be a list of {n_extra} cells (the table's "
              "extra_columns)")
    return Cell(name, args, program=program, extra=[str(x) for x in extra])


def _table(path, key, t, variables):
    if not isinstance(t, dict):
        _fail(path, key, "must be a mapping")
    for k in t:
        if k not in TABLE_KEYS:
            _fail(path, f"{key}.{k}", f"unknown key (known: {', '.join(TABLE_KEYS)})")
    kinds = t.get("columns")
    kinds = kinds if isinstance(kinds, list) and kinds else [kinds]
    for kind in kinds:
        if kind not in TABLE_KINDS:
            _fail(path, f"{key}.columns", f"must be one of {', '.join(TABLE_KINDS)} (or a list of "
                  f"them), not {kind!r}")
    extra = t.get("extra_columns", [])
    if not isinstance(extra, list) or not all(isinstance(x, str) for x in extra):
        _fail(path, f"{key}.extra_columns", "must be a list of column names")
    cells = t.get("cells")
    if not isinstance(cells, list) or not cells:
        _fail(path, f"{key}.cells", "must be a non-empty list of cells")
    cells = [_cell(path, f"{key}.cells[{i}]", c, variables, len(extra))
             for i, c in enumerate(cells)]
    return Table(t.get("title", ""), kinds, extra, t.get("about", ""), t.get("notes", ""), cells)


def parse(path, data):
    """The Sweep of a file's YAML data (SweepFileError names the key that is wrong)."""
    if not isinstance(data, dict):
        raise SweepFileError(f"{path}: not a mapping of keys (docs/sweeps.md)")
    for k in data:
        if k not in TOP_KEYS:
            _fail(path, k, f"unknown key (known: {', '.join(TOP_KEYS)})")
    name = _string(path, "sweep", data.get("sweep"))
    if not _NAME.match(name):
        _fail(path, "sweep", f"'{name}': letters, digits and _ . + - only")
    for k in ("title", "about", "notes"):
        if k in data:
            _string(path, k, data[k], allow_empty=True)
    d = dict(data)
    d["runs"] = _int(path, "runs", data.get("runs", 1), 1)
    d["seed"] = _int(path, "seed", data.get("seed", 1), 0)
    variables = data.get("vars", {})
    if not isinstance(variables, dict):
        _fail(path, "vars", "must be a mapping of names to flags")
    variables = {k: _words(path, f"vars.{k}", v) for k, v in variables.items()}
    files = data.get("files", {})
    if not isinstance(files, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in files.items()):
        _fail(path, "files", "must be a mapping of relative paths to their text")
    for f in files:
        if os.path.isabs(f) or ".." in f.split("/"):
            _fail(path, f"files.{f}", "must be a path inside the output folder")
    trees = data.get("trees", ["this"])
    if trees not in (["this"], ["other", "this"]):
        _fail(path, "trees", "must be [this] or [other, this] (two checkouts, --other DIR)")
    if "plots" in data:
        pl = data["plots"]
        if not isinstance(pl, dict) or set(pl) - {"flags", "when"} or "flags" not in pl:
            _fail(path, "plots", "must be a mapping with flags (those of launcher/mader plots) and "
                  "when (a pattern of files in OUT)")
        d["plots"] = {"flags": _words(path, "plots.flags", pl["flags"]),
                      "when": _string(path, "plots.when", pl.get("when", "*"))}
    has_tables = "tables" in data
    has_cells = "cells" in data or "columns" in data
    has_gen = "generator" in data
    if has_tables + has_cells + has_gen != 1:
        _fail(path, "tables", "give exactly one of: tables, columns with cells, generator")
    if has_gen:
        g = data["generator"]
        if not isinstance(g, dict) or g.get("kind") != "chaos":
            _fail(path, "generator.kind", "must be chaos (the one generator)")
        try:
            d["generator"] = chaos.Generator(g)
        except ValueError as e:
            raise SweepFileError(f"{path}: {e}") from None
        d["tables"] = [Table("", ["chaos"], [], "", "", [])]
    elif has_cells:
        d["tables"] = [_table(path, "cells", {"columns": data.get("columns"),
                                              "cells": data.get("cells")}, variables)]
    else:
        if not isinstance(data["tables"], list) or not data["tables"]:
            _fail(path, "tables", "must be a non-empty list of tables")
        d["tables"] = [_table(path, f"tables[{i}]", t, variables)
                       for i, t in enumerate(data["tables"])]
    seen = set()
    for t in d["tables"]:
        for c in t.cells:
            if c.name in seen:
                _fail(path, "cells", f"two cells named '{c.name}'")
            seen.add(c.name)
    return Sweep(path, d)


def resolve(name_or_path, sweeps_dir):
    """A sweep file's path: the path given, or NAME for SWEEPS/NAME.yaml."""
    if os.path.exists(name_or_path) or "/" in name_or_path or name_or_path.endswith(".yaml"):
        return name_or_path
    return os.path.join(sweeps_dir, name_or_path + ".yaml")


def load(path):
    """The Sweep in the file at `path` (SweepFileError says what is wrong)."""
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise SweepFileError(f"{path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise SweepFileError(f"{path}: not YAML{where}: {getattr(e, 'problem', None) or e}") from None
    return parse(path, data)
