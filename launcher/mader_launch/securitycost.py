"""What DDS Security costs (launcher/sweeps/security-cost.yaml, docs/security.md "Cost"): the
round trip of a 1 kB trajectory between two mader-rtt processes (program: rtt cells) and the
10-agent swap plain against --secure (cost-swap columns).

An rtt run's report.json is mader-rtt's output (rtt_median_us, rtt_p95_us, rtt_max_us,
ping_cpu_us_per_round_trip, lost); its flags: --count N --protection plain|sign|encrypt."""
import fcntl
import json
import os
import subprocess
import sys

from . import paths, report
from .results import Value, get, mean, num, v_num, v_runs, raw

COLUMNS = {
    "rtt": ["cell", "runs", "median us", "p95 us", "max us", "ping CPU us/round trip", "lost"],
    "cost-swap": ["cell", "runs", "all reached", "collision-free agents %", "completion s",
                  "iteration ms median", "iteration ms p95", "iteration CPU ms median",
                  "run CPU s"],
}
DOMAIN = 230  # swap.sh's runs take 10..229


def parse_flags(flags):
    count, protection, i = "2000", "encrypt", 0
    while i < len(flags):
        if flags[i] == "--count" and i + 1 < len(flags):
            count, i = flags[i + 1], i + 2
        elif flags[i] == "--protection" and i + 1 < len(flags):
            protection, i = flags[i + 1], i + 2
        else:
            raise ValueError(f"rtt: unknown flag {flags[i]} (--count N, --protection P)")
    if protection not in ("plain", "sign", "encrypt"):
        raise ValueError(f"rtt: --protection must be plain, sign or encrypt, not {protection}")
    return count, protection


def credentials(protection, log):
    """The credentials folder of a protection kind (made once by `mader credentials`):
    ENCRYPT's is swap.sh's ($MADER_SECURITY_DIR, default build/security), SIGN's its own."""
    if protection == "encrypt":
        d, env, agents = os.environ.get("MADER_SECURITY_DIR",
                                        os.path.join(paths.BUILD, "security")), None, "10"
    else:
        d, agents = os.path.join(paths.BUILD, "security-sign"), "2"
        env = dict(os.environ, MADER_DATA_PROTECTION="SIGN")
    subprocess.run([sys.executable, os.path.join(paths.ROOT, "launcher", "mader"), "credentials", d,
                    "--agents", agents], check=True, stdout=log, stderr=subprocess.STDOUT, env=env)
    want = "ENCRYPT" if protection == "encrypt" else "SIGN"
    with open(os.path.join(d, "governance.xml"), encoding="utf-8") as f:
        if f"<data_protection_kind>{want}" not in f.read():
            raise RuntimeError(f"{d} was made for another protection kind than {want}; remove it")
    return d


def run_rtt(flags, out_dir, log_path):
    """One round-trip measurement: pong, then ping --count N, on domain 230 (held by a lock);
    ping's JSON is the run's report.json. The exit code."""
    count, protection = parse_flags(flags)
    lock_dir = os.environ.get("MADER_DOMAIN_LOCKS",
                              os.path.join(os.environ.get("TMPDIR", "/tmp"), "mader-dds-domains"))
    os.makedirs(lock_dir, exist_ok=True)
    env = dict(os.environ,
               CYCLONEDDS_URI=f"file://{paths.ROOT}/broker-free/config/loopback.xml")
    rtt = paths.program("mader-rtt")
    with open(log_path, "w", encoding="utf-8") as log, \
            open(os.path.join(lock_dir, f"{DOMAIN}.lock"), "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            log.write(f"domain {DOMAIN} is in use by another round-trip run\n")
            return 2
        try:
            sec = [] if protection == "plain" else ["--security", credentials(protection, log)]
        except (subprocess.CalledProcessError, RuntimeError, OSError) as e:
            log.write(f"no credentials for {protection}: {e}\n")
            return 1
        common = ["--domain", str(DOMAIN), *sec]
        pong = subprocess.Popen([rtt, "--role", "pong", *common], stdout=log,
                                stderr=subprocess.STDOUT, env=env)
        try:
            with open(os.path.join(out_dir, "report.json.tmp"), "w") as out:
                rc = subprocess.run([rtt, "--role", "ping", "--count", count, *common],
                                    stdout=out, stderr=log, env=env).returncode
        finally:
            pong.terminate()
            pong.wait()
        if rc == 0:
            os.replace(os.path.join(out_dir, "report.json.tmp"),
                       os.path.join(out_dir, "report.json"))
        return rc


def _cpu_s(d):
    try:
        with open(os.path.join(d, "run.json"), encoding="utf-8") as f:
            return num(json.load(f).get("cpu_s"))
    except (OSError, ValueError):
        return float("nan")


def row(kind, label, dirs, missing, warn):
    reports, bad = [], missing
    for d in dirs:
        try:
            reports.append((d, report.load(os.path.join(d, "report.json"))))
        except report.ReportError as e:
            if warn:
                warn(str(e))
            bad += 1
    head = [Value(label, label), v_runs(len(reports), bad)]
    if kind == "rtt":
        m = lambda k: mean(num(r.get(k)) for _, r in reports)  # noqa: E731
        lost = sum(int(num(r.get("lost"), 0)) for _, r in reports)
        return head + [v_num("%.0f", m("rtt_median_us")), v_num("%.0f", m("rtt_p95_us")),
                       v_num("%.0f", m("rtt_max_us")),
                       v_num("%.0f", m("ping_cpu_us_per_round_trip")), Value(str(lost), lost)]
    m = lambda *k: mean(num(get(r, *k)) for _, r in reports)  # noqa: E731
    reached = sum(get(r, "swarm", "all_reached") is True for _, r in reports)
    cpu = mean(_cpu_s(d) for d, _ in reports)
    return head + [Value(f"{reached}/{len(reports)}", [reached, len(reports)]),
                   v_num("%.1f", m("swarm", "collision_free_percent")),
                   v_num("%.2f", m("swarm", "completion_time")),
                   v_num("%.2f", m("compute", "total_ms", "median")),
                   v_num("%.2f", m("compute", "total_ms", "p95")),
                   v_num("%.2f", m("compute", "share", "cpu_ms", "median")),
                   Value("%.1f" % cpu, raw(cpu))]
