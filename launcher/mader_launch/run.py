"""`mader run`: one swap. Starts the obstacle process, the monitor and N agent processes (each
its own process, talking over Cyclone DDS), prints the report and exits 0 only if every agent
reached its goal with no collision (the monitor's exit code otherwise; 2 on bad usage, 77 for
--netns without root, 130 when interrupted). Leaves no process and no network namespace behind,
also when interrupted (docs/launcher.md)."""
import atexit
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from . import credentials, paths, procs, rate, report, schedule, spec
from .domain import Domain, DomainError
from .netns import HUB_ADDRESS, Namespaces, NetnsError, agent_address, exec_in
from .scenario import ScenarioError, counts, from_flags, seed_of, seeded_copy

NUM = rate.NUMBER
NEEDED = ("mader-agent", "mader-monitor", "mader-obstacles", "mader-scenario")

EPILOG = """\
The rate (simulation seconds per wall second): without --rate, the default rule picks it from
the cores and the agents (docs/launcher.md, "The rate rule") and says why. Each run takes a DDS
domain of its own in [10, 229], held by a lock in $MADER_DOMAIN_LOCKS (default
${TMPDIR:-/tmp}/mader-dds-domains) for as long as the run lasts. At the end, a run whose agents
were starved of CPU (report.json "starved") is flagged, OUT/replay.html (mader-replay) replays
the run and OUT/plots/*.png and OUT/run.mcap are drawn (`mader plots OUT`); a failure of these
is printed and does not change the exit status."""


class RunExit(Exception):
    """Ends the run with `code`, printing `message` (when there is one) as the reason."""

    def __init__(self, code, message=""):
        super().__init__(message)
        self.code, self.message = code, message


def register(sub):
    p = sub.add_parser(
        "run",
        help="one swap (launch-scripts/swap.sh)",
        description=__doc__,
        epilog=EPILOG,
    )
    _scenario_flags(p.add_argument_group("the scenario"))
    _rate_flags(p.add_argument_group("rate and domain"))
    _fault_flags(p.add_argument_group("deconfliction and faults (docs/faults.md)"))
    p.set_defaults(func=main)


def _scenario_flags(s):
    for flag, default, what in (
        ("--agents", "", "N agents in a formation"),
        ("--formation", "circle", "circle|square|sphere"),
        ("--radius", "", "R of the formation"),
        ("--obstacles", "0", "K dynamic obstacles"),
        ("--static", "0", "K static pillars"),
        (
            "--seed",
            "",
            "S: the world's seed (with --scenario: the run's copy OUT/scenario.yaml has seed S)",
        ),
        ("--scenario", "", "FILE instead of the formation flags"),
        ("--timeout", "", "S (simulation seconds)"),
        ("--config", "", "agent.yaml"),
        ("--out", "", "DIR of the run's files"),
    ):
        s.add_argument(flag, default=default, metavar=flag[2:].upper(), help=what)


def _rate_flags(r):
    r.add_argument("--rate", default="", help="simulation seconds per wall second, in (0, 100]")
    r.add_argument("--cores", default="", help="the cores the rate rule counts (default: nproc)")
    r.add_argument("--print-rate", action="store_true", help="print the rate and why, and exit")
    r.add_argument(
        "--print-domain",
        action="store_true",
        help="print the DDS domain this run would get, and exit",
    )


def _fault_flags(f):
    f.add_argument("--mode", default="mader", help="mader|robust")
    for flag, default in (
        ("--delta-dc-ms", ""),
        ("--delay-ms", "0"),
        ("--jitter-ms", "0"),
        ("--loss", "0"),
        ("--dup", "0"),
        ("--reorder", "0"),
        ("--fault", ""),
        ("--fault-out", ""),
        ("--fault-obstacles", ""),
        ("--fault-seed", ""),
        ("--republish-ms", "100"),
    ):
        f.add_argument(flag, default=default)
    f.add_argument("--no-ack", action="store_true")
    for flag, meta in (
        ("--partition", "IDS@T0-T1"),
        ("--clock-offset-ms", "ID=MS"),
        ("--kill", "ID@T"),
        ("--restart", "ID@T"),
    ):
        f.add_argument(flag, action="append", default=[], metavar=meta, help="repeatable")
    f.add_argument(
        "--hostile",
        nargs="?",
        const="all",
        default="",
        metavar="KINDS",
        help="run mader-hostile (all kinds without KINDS)",
    )
    f.add_argument(
        "--hostile-auth",
        action="store_true",
        help="mader-hostile with its own identity (needs --secure)",
    )
    f.add_argument(
        "--secure",
        action="store_true",
        help="DDS Security: credentials (`mader credentials`) in $MADER_SECURITY_DIR "
        "(default build/security)",
    )
    f.add_argument(
        "--netns",
        action="store_true",
        help="every process in a network namespace of its own (root)",
    )
    f.add_argument("--dump-failures", default="", metavar="DIR")
    f.add_argument("--dump-cap", default="", metavar="N")


def main(args):
    run = Run(args)
    atexit.register(run.cleanup)
    old = {s: signal.signal(s, _interrupt) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        return run.execute()
    except RunExit as e:
        if e.message:
            print(f"mader run: {e.message}", file=sys.stderr)
        return e.code
    finally:
        run.cleanup()
        for s, h in old.items():
            signal.signal(s, h)


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def validate(a):
    """The checks of the flags that need nothing but the flags (RunExit 2 with the reason)."""
    if not a.print_rate and not a.out:
        raise RunExit(2, "--out DIR is required")
    if a.rate and not rate.valid_rate(a.rate):
        raise RunExit(2, "--rate must be a number in (0, 100]")
    if not re.fullmatch(r"[1-9][0-9]*", a.cores):
        raise RunExit(2, "--cores must be a positive integer")
    if a.mode not in ("mader", "robust"):
        raise RunExit(2, "--mode must be mader or robust")
    for v in (a.delay_ms, a.jitter_ms, a.loss, a.dup, a.reorder, a.republish_ms) + (
        (a.delta_dc_ms,) if a.delta_dc_ms else ()
    ):
        if not NUM.match(v):
            raise RunExit(2, f"'{v}' is not a non-negative number")
    if a.fault_seed and not re.fullmatch(r"[0-9]+", a.fault_seed):
        raise RunExit(2, "--fault-seed must be an integer")
    try:
        for e in a.kill + a.restart:
            schedule.check_format(e)
    except schedule.ScheduleError as e:
        raise RunExit(2, str(e)) from None
    for e in a.clock_offset_ms:
        if not re.fullmatch(r"[0-9]+=-?[0-9]+([.][0-9]+)?", e):
            raise RunExit(2, f"'{e}': expected ID=MS for --clock-offset-ms")


class Run:
    def __init__(self, args):
        self.a = args
        self.procs = procs.Procs()
        self.ns = None
        self.domain = None
        self.in_ns = {}
        self.agent_proc = {}

    # --- before anything starts -------------------------------------------------------------

    def execute(self):
        a = self.a
        try:
            self.domain = Domain()
        except DomainError:
            raise RunExit(
                2,
                "every DDS domain in [10, 229] is taken by another run "
                "(or the lock folder cannot be made)",
            ) from None
        if a.print_domain:
            print(self.domain.domain)
            return 0
        a.cores = a.cores or str(nproc())
        validate(a)
        self.spec = spec.fault_spec(a.delay_ms, a.jitter_ms, a.loss, a.dup, a.reorder, a.fault)
        self.delta_dc = a.delta_dc_ms or spec.delta_dc_ms(a.delay_ms)
        if a.print_rate and not a.scenario:
            return self.print_rate_from_flags()
        self.ensure_built()
        if not a.print_rate:
            os.makedirs(a.out, exist_ok=True)
        self.scenario = self.make_scenario()
        self.read_counts()
        if a.print_rate:
            print(f"rate {self.rate} ({self.rate_why})")
            return 0
        self.prepare()
        return self.launch()

    def print_rate_from_flags(self):
        a = self.a
        if not (re.fullmatch(r"[0-9]+", a.agents) and re.fullmatch(r"[0-9]+", a.obstacles)):
            raise RunExit(2, "--print-rate needs --agents N (and --obstacles K) or --scenario")
        if a.rate:
            print(f"rate {a.rate} (given by --rate)")
        else:
            r, why = rate.rate_rule(int(a.cores), int(a.agents), int(a.obstacles))
            print(f"rate {r} (default rule: {why})")
        return 0

    def ensure_built(self):
        if self.a.print_rate and os.access(paths.program("mader-scenario"), os.X_OK):
            return
        if all(os.access(paths.program(p), os.X_OK) for p in NEEDED):
            return
        r = subprocess.run(
            ["bash", os.path.join(paths.ROOT, "launch-scripts", "build.sh")],
            stdout=subprocess.DEVNULL,
        )
        if r.returncode != 0:
            raise RunExit(r.returncode, "the build failed")
        missing = [p for p in NEEDED if not os.access(paths.program(p), os.X_OK)]
        if missing:
            raise RunExit(2, f"not built in {paths.BUILD}: {', '.join(missing)}")

    def make_scenario(self):
        a = self.a
        if not a.scenario:
            if not (re.fullmatch(r"[0-9]+", a.agents) and NUM.match(a.radius)):
                raise RunExit(2, "--agents N and --radius R are required without --scenario")
            seed = a.seed or "1"
            if not all(re.fullmatch(r"[0-9]+", x) for x in (a.obstacles, a.static, seed)):
                raise RunExit(2, "--obstacles, --static, --seed must be integers")
            text = from_flags(
                a.formation, a.agents, a.radius, seed, a.timeout, a.obstacles, a.static
            )
            if a.print_rate:
                fd, path = tempfile.mkstemp(prefix="swap-rate.", suffix=".yaml")
                os.close(fd)
                self.temp_scenario = path
            else:
                path = os.path.join(a.out, "scenario.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            return path
        if a.seed and not a.print_rate:
            # The scenario with the run's seed (the counts, and so the rate, do not depend on it).
            dst = os.path.join(a.out, "scenario.yaml")
            try:
                seeded_copy(a.scenario, a.seed, dst)
            except ScenarioError as e:
                raise RunExit(e.code, str(e)) from None
            return dst
        return a.scenario

    def scenario_tool(self, flag):
        r = subprocess.run(
            [paths.program("mader-scenario"), flag, self.scenario],
            stdout=subprocess.PIPE,
            text=True,
        )
        if r.returncode != 0:
            raise RunExit(r.returncode)
        return r.stdout.rstrip("\n")

    def read_counts(self):
        summary = self.scenario_tool("--check")
        got = counts(summary)
        if got is None:
            raise RunExit(2, f"cannot read the counts from '{summary}'")
        self.n_agents, self.n_dynamic = got
        if self.a.rate:
            self.rate, self.rate_why = self.a.rate, "given by --rate"
        else:
            r, why = rate.rate_rule(int(self.a.cores), self.n_agents, self.n_dynamic)
            self.rate, self.rate_why = r, f"default rule: {why}"

    def prepare(self):
        a = self.a
        fs = a.fault_seed or seed_of(self.scenario) or ""
        self.fault_seed = fs if re.fullmatch(r"[0-9]+", fs) else "1"
        uri = "netns.xml" if a.netns else "loopback.xml"
        if a.netns:
            self.check_netns()
        os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(
            paths.ROOT, "broker-free", "config", uri
        )
        self.agent_lines = [
            line for line in self.scenario_tool("--agents").split("\n") if line.strip()
        ]
        self.ids = [line.split()[0] for line in self.agent_lines]
        self.lines = dict(zip(self.ids, self.agent_lines))
        try:
            self.events = schedule.build(a.kill, a.restart, set(self.ids))
        except schedule.ScheduleError as e:
            raise RunExit(2, str(e)) from None
        self.sec = []
        if a.secure:
            self.make_credentials()
        elif a.hostile_auth:
            raise RunExit(2, "--hostile-auth needs --secure")
        self.epoch = spec.epoch(time.time(), len(self.ids), a.netns)

    def check_netns(self):
        if os.geteuid() != 0:
            raise RunExit(77, "--netns needs root (network namespaces, iptables NFQUEUE)")
        for t in ("ip", "iptables-legacy"):
            if not shutil.which(t):
                raise RunExit(2, f"--netns needs {t} (launch-scripts/deps.sh installs it)")
        if not os.access(paths.program("mader-netq"), os.X_OK):
            raise RunExit(2, f"--netns needs {paths.program('mader-netq')}")

    def make_credentials(self):
        if self.a.netns:
            raise RunExit(2, "--secure and --netns together are not supported")
        sec_dir = os.environ.get("MADER_SECURITY_DIR") or os.path.join(paths.BUILD, "security")
        max_id = max((int(i) for i in self.ids), default=-1)
        if credentials.make(sec_dir, max_id + 1) != 0:
            raise RunExit(2, f"--secure: cannot make the credentials in {sec_dir}")
        self.sec = ["--security", sec_dir]

    # --- the run ------------------------------------------------------------------------------

    def common(self):
        return ["--domain", str(self.domain.domain), "--epoch", self.epoch, "--rate", self.rate]

    def out(self, name):
        return os.path.join(self.a.out, name)

    def launch(self):
        hub = self.setup_netns() if self.a.netns else None
        obstacles = [paths.program("mader-obstacles"), "--scenario", self.scenario]
        self.procs.start(
            exec_in(hub) + obstacles + self.common() + self.sec, stderr=self.out("obstacles.err")
        )
        self.monitor = self.procs.start(
            exec_in(hub) + self.monitor_args(), stderr=self.out("monitor.err")
        )
        for ident in self.ids:
            self.start_agent(ident)
        if self.a.hostile:
            self.procs.start(
                exec_in(hub) + self.hostile_args(),
                stdout=self.out("hostile.out"),
                stderr=self.out("hostile.err"),
            )
        print(self.header(), flush=True)
        wait = lambda t: procs.wait_until(self.monitor, t)  # noqa: E731
        schedule.run(self.events, self.epoch, self.rate, wait, self.do_event)
        rc = _exit_code(self.monitor.wait())
        if rc == 2:
            refused = _tail(self.out("monitor.err"), 2)
            print(f"mader run: the monitor refused its arguments: {refused}", file=sys.stderr)
        self.cleanup()
        self.replay_page()
        self.starved_warning()
        self.plots()
        return rc

    def monitor_args(self):
        a = self.a
        args = [paths.program("mader-monitor"), "--scenario", self.scenario, "--out", a.out]
        args += self.common() + self.sec
        if a.timeout:
            args += ["--timeout", a.timeout]
        # The monitor knows when agents are dead: collisions involving a dead agent are counted
        # apart in report.json (safety.dead_agent_events).
        for e in a.kill:
            args += ["--kill", e]
        for e in a.restart:
            args += ["--restart", e]
        return args

    def hostile_args(self):
        args = [paths.program("mader-hostile"), *self.common(), "--kinds", self.a.hostile]
        args += ["--seed", self.fault_seed]
        return args + (self.sec if self.a.hostile_auth else [])

    def header(self):
        a = self.a
        fault = f", fault {self.spec}" if self.spec else ""
        secure = ", secure" if a.secure else ""
        return (
            f"swap: {len(self.ids)} agents, domain {self.domain.domain}, rate {self.rate} "
            f"({self.rate_why}), mode {a.mode}{fault}{secure}, scenario {self.scenario}, "
            f"out {a.out}"
        )

    def agent_args(self, ident):
        a = self.a
        _, start, goal, he, vmax, amax, ws = self.lines[ident].split()[:7]
        args = [paths.program("mader-agent"), "--id", ident, "--start", start, "--goal", goal]
        args += _pairs(("--half-extent", he), ("--v-max", vmax), ("--a-max", amax))
        args += ["--workspace", ws, *self.common(), "--mode", a.mode]
        args += _pairs(("--delta-dc-ms", self.delta_dc), ("--fault-seed", self.fault_seed))
        args += _pairs(("--republish-ms", a.republish_ms), ("--peers", ",".join(self.ids)))
        args += self.sec + ["--vehicle-file", self.out(f"vehicle{ident}.json")]
        args += _pairs(("--config", a.config))
        args += ["--no-ack"] if a.no_ack else []
        args += _pairs(("--dump-failures", a.dump_failures), ("--dump-cap", a.dump_cap))
        # In namespaces the kernel path applies the inter-agent faults; otherwise the shim does.
        args += _pairs(("--fault", "" if a.netns else self.spec))
        args += _pairs(("--fault-out", a.fault_out), ("--fault-obstacles", a.fault_obstacles))
        for p in [] if a.netns else a.partition:
            args += ["--partition", p]
        for o in a.clock_offset_ms:
            oid, ms = o.split("=", 1)
            if oid == ident:
                args += ["--clock-offset", spec.clock_offset_s(ms)]
        return args

    def start_agent(self, ident, recover=False):
        """Starts agent `ident` (again, with --recover and its stderr appended to, when recover)."""
        args = self.agent_args(ident) + (["--recover"] if recover else [])
        err = ("+" if recover else "") + self.out(f"agent{ident}.err")
        self.agent_proc[ident] = self.procs.start(exec_in(self.in_ns.get(ident)) + args, stderr=err)

    def do_event(self, e):
        if e.what == "kill":
            p = self.agent_proc[e.id]
            print(f"swap: t={e.t} kill -9 agent {e.id} (pid {p.pid})", flush=True)
            if p.poll() is None:
                p.send_signal(signal.SIGKILL)
            p.wait()
        else:
            print(f"swap: t={e.t} restart agent {e.id}", flush=True)
            self.start_agent(e.id, recover=True)

    def setup_netns(self):
        """The namespaces (names unique to this run), the NFQUEUE rules and mader-netq per agent;
        returns the hub namespace's name."""
        tag = f"md{os.getpid()}"
        self.ns = Namespaces(tag)
        try:
            self.ns.make_switch()
        except NetnsError as e:
            with open(self.out("netns.err"), "w", encoding="utf-8") as f:
                f.write(str(e) + "\n")
            raise RunExit(
                77,
                f"--netns: cannot create a network namespace here ({e}); needs root "
                "with CAP_SYS_ADMIN and CAP_NET_ADMIN",
            ) from None
        try:
            self.ns.make(f"{tag}-hub", "hub", HUB_ADDRESS)
            for ident in self.ids:
                if int(ident) > 250:
                    raise RunExit(2, "--netns addresses agents 0..250 only")
                name = self.in_ns[ident] = f"{tag}-a{ident}"
                self.ns.make(name, f"a{ident}", agent_address(ident))
                self.ns.queue_agent_input(name)
                self.procs.start(
                    exec_in(name) + self.netq_args(ident),
                    stdout=self.out(f"netq{ident}.out"),
                    stderr=self.out(f"netq{ident}.err"),
                )
        except NetnsError as e:
            raise RunExit(1, f"--netns: {e}") from None
        for ident in self.ids:
            self.wait_netq_ready(ident)
        return f"{tag}-hub"

    def netq_args(self, ident):
        """mader-netq of agent `ident`: the packets from the other agents (delay, loss, cuts)."""
        args = [paths.program("mader-netq"), "--queue", "0", "--id", ident]
        args += _pairs(("--seed", self.fault_seed), ("--epoch", self.epoch), ("--rate", self.rate))
        args += _pairs(("--fault", self.spec))
        for p in self.a.partition:
            args += ["--partition", p]
        return args

    def wait_netq_ready(self, ident):
        path = self.out(f"netq{ident}.out")
        for _ in range(100):
            if _contains(path, "ready"):
                return
            time.sleep(0.05)
        if not _contains(path, "ready"):
            raise RunExit(
                1, f"mader-netq {ident} did not start: {_tail(self.out(f'netq{ident}.err'), 100)}"
            )

    # --- after the run ------------------------------------------------------------------------

    def replay_page(self):
        """OUT/replay.html from OUT/run.jsonl (docs/replay.md); a failure is printed only."""
        out, replay = self.a.out, paths.program("mader-replay")
        log = self.out("run.jsonl")
        if not (os.path.isfile(log) and os.path.getsize(log) > 0):
            print(f"swap: no replay page: the monitor wrote no {log}", file=sys.stderr)
        elif not os.access(replay, os.X_OK):
            print(
                f"swap: no replay page: {replay} is not built "
                "(cmake --build build --target mader-replay)",
                file=sys.stderr,
            )
        else:
            with open(self.out("replay.out"), "wb") as o, open(self.out("replay.err"), "wb") as e:
                rc = subprocess.run([replay, out], stdout=o, stderr=e).returncode
            if rc == 0:
                print(f"swap: replay {self.out('replay.html')}", flush=True)
            else:
                print(
                    f"swap: the replay page was not written: {_tail(self.out('replay.err'), 3)}",
                    file=sys.stderr,
                )

    def starved_warning(self):
        """Starved agents (docs/runtime.md, "Compute share"): their figures are the machine's."""
        try:
            r = report.load(self.out("report.json"))
        except report.ReportError:
            return
        if r.get("starved") is True:
            print(
                f"swap: WARNING: the agents were starved of CPU at rate {self.rate} on "
                f"{nproc()} cores ({r.get('starved_reason', '')})."
            )
            print(
                "swap: WARNING: their compute figures, over-budget plans and deadlines are the "
                "machine's, not the planner's; a lower --rate gives each agent more CPU per "
                "simulated second.",
                flush=True,
            )

    def plots(self):
        """OUT/plots/*.png and OUT/run.mcap (`mader plots OUT`); a failure is printed only."""
        log = self.out("plots.log")
        with open(log, "wb") as f:
            rc = subprocess.run(
                [
                    sys.executable,
                    os.path.join(paths.ROOT, "launcher", "mader"),
                    "plots",
                    self.a.out,
                ],
                stdout=f,
                stderr=subprocess.STDOUT,
            ).returncode
        if rc != 0:
            print(
                f"swap: plots failed, the run's status is unchanged ({log}: {_tail(log, 1)})",
                file=sys.stderr,
            )

    def cleanup(self):
        """Every process started: TERM, then KILL after about 2 s; every namespace deleted. Signals
        wait until it is done."""
        old = signal.pthread_sigmask(
            signal.SIG_BLOCK, (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
        )
        try:
            self.procs.stop_all()
            if self.ns:
                self.ns.delete_all()
            path = getattr(self, "temp_scenario", None)
            if path and os.path.exists(path):
                os.remove(path)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _pairs(*pairs):
    """[flag, value, ...] for the pairs whose value is not empty."""
    return [x for flag, value in pairs if value for x in (flag, value)]


def nproc():
    """The cores this process may run on, as nproc(1) counts them."""
    return len(os.sched_getaffinity(0))


def _exit_code(returncode):
    return 128 - returncode if returncode < 0 else returncode


def _contains(path, word):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return word in f.read()
    except OSError:
        return False


def _tail(path, n):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return "\n".join(f.read().splitlines()[-n:])
    except OSError:
        return ""
