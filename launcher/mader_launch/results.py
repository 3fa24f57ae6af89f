"""The rows of a sweep's results table, from its runs' report.json files (read by report.load).

One row per cell: the figures of its finished runs, in the columns of a table kind:
  swap              completion, distance, stops, compute and commit rate (the swap figures)
  faults            travel time, late, dropped and rejected messages, largest jump of a path
  safety            workspace violations, agents at goal, CPU share, starved runs, escapes
  paper-corridor    Table III of the MADER paper: stops, time to goal, mean vx
  paper-swarm       Fig. 14/15: stops per agent, collisions, agents at goal, completion
  paper-square      Table IV: computation, execution and total times, distance, safety ratios
  paper-seeds       the demo with other seeds
(The chaos sweep's rows, one per run, are chaos.py's.) The figures and their formats are those
the project's tables have always had (docs/sweeps.md, "Columns"). A cell is a list of Value:
the text of the markdown table and the raw figure of results/<sweep>.json."""
import math

from . import report as report_mod

NAN = math.nan


class Value:
    """One cell of a row: its text in the table and its figure (a number, a list, or None)."""

    def __init__(self, text, raw):
        self.text = text
        self.raw = raw

    def __repr__(self):
        return f"Value({self.text!r}, {self.raw!r})"


# ---------------------------------------------------------------- numbers and their formats

def num(x, fallback=NAN):
    """x as a float when it is a JSON number (not a bool), else the fallback."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return fallback
    return float(x)


def get(d, *keys):
    """d[k1][k2]... or None where a level is missing or not an object."""
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def mean(xs):
    """The mean of all the values (NaN among them gives NaN); NaN for none."""
    xs = list(xs)
    return sum(xs) / len(xs) if xs else NAN


def finite(xs):
    return [x for x in xs if math.isfinite(x)]


def finite_mean(xs):
    return mean(finite(xs))


def quantile(xs, q):
    """Of the finite values, linear between the two nearest ranks (the project's one quantile,
    core/src/statistics.cpp); NaN for none."""
    v = sorted(finite(xs))
    if not v or not 0.0 <= q <= 1.0:
        return NAN
    pos = q * (len(v) - 1)
    i = int(math.floor(pos))
    if i + 1 >= len(v):
        return v[-1]
    return v[i] + (pos - i) * (v[i + 1] - v[i])


def median(xs):
    return quantile(xs, 0.5)


def stddev(xs):
    """The sample standard deviation (n - 1) of the finite values; NaN for fewer than two."""
    f = finite(xs)
    if len(f) < 2:
        return NAN
    m = mean(f)
    return math.sqrt(sum((x - m) ** 2 for x in f) / (len(f) - 1))


def raw(x):
    """A figure for JSON: None for NaN and infinities."""
    return x if isinstance(x, int) or math.isfinite(x) else None


def c_fmt(f, x):
    """printf-style, NaN and infinities as C prints them ("nan", "inf")."""
    return f % x


def dash_fmt(f, x):
    """printf-style; "-" when x is not finite."""
    return f % x if math.isfinite(x) else "-"


def v_num(f, x):
    return Value(c_fmt(f, x), raw(x))


def v_int(n):
    return Value(str(n), n)


def v_of(n, total):
    return Value(f"{n}/{total}", [n, total])


def v_mean_sd(xs, f="%.2f"):
    m, s = finite_mean(xs), stddev(xs)
    return Value(f"{dash_fmt(f, m)} ± {dash_fmt(f, s)}", [raw(m), raw(s)])


def v_dash(f, x):
    return Value(dash_fmt(f, x), raw(x))


def v_runs(runs, bad):
    text = str(runs) + (f" (+{bad} without report)" if bad else "")
    return Value(text, {"runs": runs, "without_report": bad})


# ---------------------------------------------------------------- the kinds of table

COLUMNS = {
    "swap": ["cell", "runs", "collision-free runs", "all reached", "collision-free agents %",
             "completion s (mean, median)", "total distance m", "stops/run", "min safety ratio",
             "compute ms median / p95", "commit rate"],
    "faults": ["cell", "runs", "collision-free runs", "collision-free agents %", "all reached",
               "mean travel time s", "stops/run", "late msgs/run", "dropped msgs/run",
               "rejected msgs/run", "max jump m", "min safety ratio"],
    "safety": ["cell", "runs", "collision-free runs", "collision events", "workspace violations",
               "agents at goal", "completion s (median)", "min safety ratio",
               "CPU share (median)", "over budget + deadline %", "starved runs", "escapes/run"],
    "paper-corridor": ["cell", "runs", "rate", "stops", "time to goal s", "mean vx m/s",
                       "collision-free runs", "collision events", "runs at goal", "starved runs"],
    "paper-swarm": ["cell", "runs", "rate", "stops per agent", "collision-free runs",
                    "collision events", "agents at goal %", "completion s",
                    "min safety ratio (box)", "starved runs"],
    "paper-square": ["cell", "runs", "rate", "computation s (t1st start)", "t_last start s",
                     "t_1st end s", "execution s (t_last end - t_1st start)",
                     "total s (t_last end)", "total distance m", "safety ratio, Euclidean",
                     "safety ratio, box", "collision-free runs", "runs at goal", "starved runs"],
    "paper-seeds": ["cell", "runs", "rate", "collision-free runs", "runs with all agents at goal",
                    "collision events", "agents at goal", "completion s (median)",
                    "min safety ratio (box)", "starved runs"],
}
KINDS = tuple(COLUMNS)


class _Runs:
    """What the swap, faults and safety columns take from each report."""

    def __init__(self):
        self.runs = self.clean = self.reached = 0
        self.events = self.ws_violations = self.at_goal = self.agents = self.starved = 0
        self.max_jump = 0.0
        self.min_ratio = math.inf
        for k in ("completion", "distance", "stops", "cf_agents", "med_ms", "p95_ms", "commit",
                  "travel", "late", "dropped", "rejected", "share", "late_frac", "escapes"):
            setattr(self, k, [])

    def add(self, r):
        self.runs += 1
        sw, sf, comp = get(r, "swarm"), get(r, "safety"), get(r, "compute")
        events = num(get(sf, "collision_events"), 1)
        if events == 0:
            self.clean += 1
        if get(sw, "all_reached") is True:
            self.reached += 1
            self.completion.append(num(get(sw, "completion_time")))
        self.distance.append(num(get(sw, "total_distance")))
        self.stops.append(num(get(sw, "total_stops")))
        self.cf_agents.append(num(get(sw, "collision_free_percent")))
        self.min_ratio = min(self.min_ratio, num(get(sf, "min", "ratio"), math.inf))
        self.med_ms.append(num(get(comp, "total_ms", "median")))
        self.p95_ms.append(num(get(comp, "total_ms", "p95")))
        self.commit.append(num(get(comp, "commit_rate")))
        agents = r.get("agents") if isinstance(r.get("agents"), list) else []
        arrivals = []
        for a in agents:
            if isinstance(a, dict) and a.get("reached") is True:
                arrivals.append(num(a.get("arrival_time")))
            self.max_jump = max(self.max_jump, num(get(a, "max_position_jump"), 0.0))
        if arrivals:
            self.travel.append(mean(arrivals))
        self.events += int(num(get(sf, "collision_events"), 0))
        self.ws_violations += int(num(get(r, "workspace", "violations"), 0))
        self.agents += len(agents)
        self.at_goal += len(arrivals)
        self.starved += get(r, "starved") is True
        share = get(comp, "share")
        self.share.append(num(get(share, "share_median")))
        self.late_frac.append(100.0 * (num(get(share, "over_budget_fraction"), 0)
                                       + num(get(share, "deadline_fraction"), 0)))
        self.escapes.append(num(get(comp, "outcomes", "escape_committed"), 0))
        faults = get(r, "faults") if isinstance(get(r, "faults"), dict) else {}
        self.late.append(num(faults.get("late", 0)))
        self.dropped.append(num(faults.get("dropped", 0)))
        self.rejected.append(num(get(r, "rejected_samples"), 0.0))


def _swap_row(p):
    return [v_int(p.clean), v_int(p.reached), v_num("%.1f", mean(p.cf_agents)),
            Value(f"{c_fmt('%.2f', mean(p.completion))}, {c_fmt('%.2f', median(p.completion))}",
                  [raw(mean(p.completion)), raw(median(p.completion))]),
            v_num("%.1f", mean(p.distance)), v_num("%.2f", mean(p.stops)),
            v_num("%.3f", p.min_ratio),
            Value(f"{c_fmt('%.1f', median(p.med_ms))} / {c_fmt('%.1f', median(p.p95_ms))}",
                  [raw(median(p.med_ms)), raw(median(p.p95_ms))]),
            v_num("%.3f", mean(p.commit))]


def _faults_row(p):
    return [v_int(p.clean), v_num("%.1f", mean(p.cf_agents)), v_int(p.reached),
            v_num("%.2f", mean(p.travel)), v_num("%.2f", mean(p.stops)),
            v_num("%.1f", mean(p.late)), v_num("%.1f", mean(p.dropped)),
            v_num("%.1f", mean(p.rejected)), v_num("%.2g", p.max_jump),
            v_num("%.3f", p.min_ratio)]


def _safety_row(p):
    return [v_int(p.clean), v_int(p.events), v_int(p.ws_violations), v_of(p.at_goal, p.agents),
            v_num("%.2f", median(p.completion)), v_num("%.3f", p.min_ratio),
            v_num("%.2f", median(p.share)), v_num("%.1f", median(p.late_frac)),
            v_int(p.starved), v_num("%.1f", mean(p.escapes))]


class RunError(Exception):
    """A report the paper's columns cannot take (why, in the message)."""


class _PaperRuns:
    """What the paper's columns take from each report; a report they cannot take is refused
    whole (RunError) before anything of it is counted."""

    def __init__(self):
        self.runs = self.clean = self.reached = 0
        self.events = self.agents = self.at_goal = self.starved = 0
        self.min_ratio = self.min_euclid = math.inf
        self.rates = set()
        for k in ("stops", "stops_per_agent", "completion", "mean_vx", "distance",
                  "first_departure", "last_departure", "first_arrival", "execution"):
            setattr(self, k, [])

    @staticmethod
    def _need(d, key, what):
        if not isinstance(d, dict) or key not in d:
            raise RunError(f"no {what}")
        return d[key]

    def add(self, r):
        if "error" in r:
            raise RunError(f"error {r['error']!r}")
        if r.get("end_reason") == "interrupted":
            raise RunError("the run was interrupted")
        rate = num(r.get("rate"))
        if not rate > 0:
            raise RunError("no rate")
        sw = self._need(r, "swarm", "swarm")
        sf = self._need(r, "safety", "safety")
        agents = self._need(r, "agents", "agents")
        if not isinstance(agents, list) or not agents:
            raise RunError("no agents")
        events = num(self._need(sf, "collision_events", "collision_events"))
        if not math.isfinite(events):
            raise RunError("no collision_events")
        stops = num(self._need(sw, "total_stops", "swarm.total_stops"))
        distance = num(self._need(sw, "total_distance", "swarm.total_distance"))
        box = num(self._need(self._need(sf, "min", "safety.min"), "ratio", "safety.min.ratio"),
                  math.inf)
        all_reached = sw.get("all_reached") is True
        if all_reached:
            total = num(self._need(sw, "completion_time", "swarm.completion_time"))
        self.runs += 1
        self.rates.add(rate)
        self.events += int(events)
        self.clean += events == 0
        self.reached += all_reached
        self.stops.append(stops)
        self.stops_per_agent.append(stops / len(agents))
        self.distance.append(distance)
        self.min_ratio = min(self.min_ratio, box)
        self.min_euclid = min(self.min_euclid,
                              num(get(sf, "agent_agent_euclidean", "ratio"), math.inf))
        self.agents += len(agents)
        vx = []
        for a in agents:
            self.at_goal += get(a, "reached") is True
            v = get(a, "mean_velocity")
            if isinstance(v, list) and v:
                vx.append(num(v[0]))
        self.starved += r.get("starved") is True
        if not all_reached:
            return  # the times to the goal are of the runs that completed
        first = num(sw.get("first_departure"))
        self.completion.append(total)
        self.mean_vx.append(finite_mean(vx))
        self.first_departure.append(first)
        self.last_departure.append(num(sw.get("last_departure")))
        self.first_arrival.append(num(sw.get("first_arrival")))
        self.execution.append(total - first)


def _paper_row(kind, p):
    rates = ", ".join("%g" % x for x in sorted(p.rates)) or "-"
    head = [Value(rates, sorted(p.rates))]
    of = p.runs
    if kind == "paper-corridor":
        return head + [v_mean_sd(p.stops), v_mean_sd(p.completion), v_mean_sd(p.mean_vx),
                       v_of(p.clean, of), v_int(p.events), v_of(p.reached, of),
                       v_int(p.starved)]
    at_goal = 100.0 * p.at_goal / p.agents if p.agents > 0 else NAN
    if kind == "paper-swarm":
        return head + [v_mean_sd(p.stops_per_agent, "%.3f"), v_of(p.clean, of), v_int(p.events),
                       v_dash("%.1f", at_goal), v_mean_sd(p.completion),
                       v_dash("%.3f", p.min_ratio), v_int(p.starved)]
    if kind == "paper-square":
        return head + [v_dash("%.3f", finite_mean(x)) for x in
                       (p.first_departure, p.last_departure, p.first_arrival, p.execution,
                        p.completion, p.distance)] + [
            v_dash("%.3f", p.min_euclid), v_dash("%.3f", p.min_ratio), v_of(p.clean, of),
            v_of(p.reached, of), v_int(p.starved)]
    return head + [v_of(p.clean, of), v_of(p.reached, of), v_int(p.events),
                   v_of(p.at_goal, p.agents), v_dash("%.2f", median(p.completion)),
                   v_dash("%.3f", p.min_ratio), v_int(p.starved)]


def row(kind, label, run_dirs, missing=0, warn=None):
    """The row of one cell: its label, then the figures of the reports in run_dirs, in the
    columns of `kind`. `missing` runs of the cell are not done (no report, or not finished):
    counted apart in the runs column. A report that cannot be read, or that the paper's columns
    refuse, is counted with them, and `warn(message)` is told why."""
    if kind not in COLUMNS:
        raise ValueError(f"no table kind '{kind}' (one of {', '.join(KINDS)})")
    paper = kind.startswith("paper-")
    p = _PaperRuns() if paper else _Runs()
    bad = missing
    for d in run_dirs:
        path = f"{d}/report.json"
        try:
            p.add(report_mod.load(path))
        except (report_mod.ReportError, RunError) as e:
            if warn:
                warn(f"{path}: {e}" if isinstance(e, RunError) else str(e))
            bad += 1
    figures = (_paper_row(kind, p) if paper else
               {"swap": _swap_row, "faults": _faults_row, "safety": _safety_row}[kind](p))
    return [Value(label, label), v_runs(p.runs, bad)] + figures


# ---------------------------------------------------------------- markdown

def md_header(columns):
    return "| " + " | ".join(columns) + " |\n" + "|" + "---|" * len(columns)


def md_row(cells):
    return "| " + " | ".join(c.text for c in cells) + " |"
