"""`mader tsan [FILTER]`: the agent's threads under ThreadSanitizer. Builds the agent tests with
-fsanitize=thread into build-tsan/ and runs them (agent_node_test runs whole agents, their
receiving, state and replanning threads live, on the in-memory transport), with the gtest
filter FILTER (default *). Exits non-zero on any report."""
import os
import subprocess

from . import paths

TESTS = ("agent_node_test", "inbox_test", "commit_controller_test", "recovery_test")


def register(sub):
    p = sub.add_parser(
        "tsan",
        help="the agent tests under ThreadSanitizer",
        description=__doc__,
    )
    p.add_argument("filter", nargs="?", default="*", metavar="FILTER", help="a gtest filter")
    p.set_defaults(func=main)


def main(args):
    steps = [["bash", os.path.join(paths.ROOT, "launch-scripts", "deps.sh")]]
    folder = os.path.join(paths.ROOT, "build-tsan")
    if not os.path.isfile(os.path.join(folder, "CMakeCache.txt")):
        steps.append(
            [
                "cmake",
                "-S",
                paths.ROOT,
                "-B",
                folder,
                "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
                "-DMADER_SANITIZE=thread",
            ]
        )
    steps.append(["cmake", "--build", folder, "-j", str(os.cpu_count() or 2), "--target", *TESTS])
    for step in steps:
        rc = subprocess.run(step).returncode
        if rc != 0:
            return rc
    env = dict(
        os.environ,
        TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 "
        + os.environ.get("TSAN_OPTIONS", ""),
    )
    for t in TESTS:
        print(f"tsan: {t}", flush=True)
        rc = subprocess.run(
            [os.path.join(folder, "tests", t), f"--gtest_filter={args.filter}"], env=env
        ).returncode
        if rc != 0:
            return rc
    print("tsan: no reports")
    return 0
