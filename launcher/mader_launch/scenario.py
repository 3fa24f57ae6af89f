"""The scenario of a run: written from the flags, or a copy of a file with the run's own seed
(docs/scenarios.md: `seed` drives obstacles.random), and read back through mader-scenario."""
import os
import re
import subprocess

from . import paths

MAX_SEED = 4294967295
_OCTOMAP = re.compile(r'^(\s*octomap:\s*)("?)([^/"\s][^"\s]*)')


class ScenarioError(ValueError):
    """Bad arguments (code 2) or a copy that is not a valid scenario (code 1)."""

    def __init__(self, message, code=2):
        super().__init__(message)
        self.code = code


def from_flags(formation, agents, radius, seed, timeout, dynamic, pillars, z=1):
    """The text of a scenario of a formation, with random obstacles when asked for."""
    lines = [f"name: {formation}{agents}", f"seed: {seed}"]
    if timeout:
        lines.append(f"timeout: {timeout}")
    lines.append(f"formation: {{type: {formation}, agents: {agents}, radius: {radius}, z: {z}}}")
    if int(dynamic) > 0 or int(pillars) > 0:
        lines += [
            "obstacles:",
            f"  random: {{dynamic: {dynamic}, pillars: {pillars}, radius: {radius}}}",
        ]
    return "\n".join(lines) + "\n"


def with_seed(text, seed, stem, src_dir):
    """The text of a scenario with another seed: top-level `seed:` replaced (or added), `name:`
    added (the file's stem) when missing, a relative `octomap:` path made absolute (it is
    relative to the original's folder, src_dir)."""
    out, seeded, named = [], False, False
    for line in text.splitlines():
        if line.startswith("seed:"):
            line, seeded = f"seed: {seed}", True
        elif line.startswith("name:"):
            named = True
        out.append(
            _OCTOMAP.sub(lambda m: f"{m.group(1)}{m.group(2)}{src_dir}/{m.group(3)}", line, 1)
        )
    if not seeded:
        out.append(f"seed: {seed}")
    if not named:
        out.append(f"name: {stem}")
    return "\n".join(out) + "\n"


def check_seed(seed):
    """The seed as an int; ScenarioError unless it is an integer in [0, 4294967295]."""
    if not re.fullmatch(r"[0-9]{1,10}", seed) or int(seed) > MAX_SEED:
        raise ScenarioError(f"the seed must be an integer in [0, {MAX_SEED}], not '{seed}'")
    return int(seed)


def seeded_copy(src, seed, dst):
    """Writes to dst the copy of scenario file src with seed `seed`, validated with
    mader-scenario --check when that is built (ScenarioError with code 1 when not valid)."""
    if not os.path.isfile(src):
        raise ScenarioError(f"no scenario file '{src}'")
    value = check_seed(str(seed))
    if os.path.realpath(dst) == os.path.realpath(src):
        raise ScenarioError(f"the copy would overwrite '{src}'")
    src_dir = os.path.dirname(os.path.abspath(src))
    stem = os.path.splitext(os.path.basename(src))[0]
    with open(src, encoding="utf-8") as f:
        text = with_seed(f.read(), value, stem, src_dir)
    tmp = f"{dst}.tmp.{os.getpid()}"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        checker = paths.program("mader-scenario")
        if (
            os.access(checker, os.X_OK)
            and subprocess.run([checker, "--check", tmp], stdout=subprocess.DEVNULL).returncode != 0
        ):
            raise ScenarioError(f"the copy of '{src}' with seed {seed} is not a valid scenario", 1)
        os.replace(tmp, dst)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def counts(summary):
    """(agents, dynamic obstacles) from mader-scenario --check's line
    "NAME: N agents, K dynamic obstacles, ..." (None when it is not such a line)."""
    a = re.search(r".*: ([0-9]+) agents, ", summary)
    d = re.search(r".* ([0-9]+) dynamic obstacles", summary)
    return (int(a.group(1)), int(d.group(1))) if a and d else None


def seed_of(path):
    """The second field of the first top-level `seed:` line, or None."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("seed:"):
                fields = line.split()
                return fields[1] if len(fields) > 1 else ""
    return None
