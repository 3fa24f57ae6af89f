#!/usr/bin/env python3
"""Fails when a function outside the tests is longer than the limit (80 lines by default).

Lengths are universal-ctags' (first to last line of each function's definition), over every C++
source of the project but tests/ and build trees. Prints the longest ones either way.
  function_lengths.py [--root DIR] [--limit N] [--show K]"""
import argparse
import os
import shutil
import subprocess
import sys

ROOMS = ("core", "sim", "cli", "broker-free", "agent", "obstacles", "scenario", "monitor", "bench")


def measure(root):
    """[(length, name, path)] of every function ctags finds in the rooms under root."""
    dirs = [d for d in ROOMS if os.path.isdir(os.path.join(root, d))]
    out = subprocess.run(
        ["ctags", "-R", "--languages=C++", "--kinds-C++=f", "--fields=+ne", "-x",
         "--_xformat=%{end} %{line} %N %F"] + dirs,
        cwd=root, check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        end, start, name, path = line.split(" ", 3)
        if end.isdigit() and start.isdigit():
            found.append((int(end) - int(start) + 1, name, path))
    return sorted(found, reverse=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))))
    parser.add_argument("--limit", type=int, default=80)
    parser.add_argument("--show", type=int, default=10)
    args = parser.parse_args()
    if shutil.which("ctags") is None:
        print("function_lengths: ctags (universal-ctags) is not installed", file=sys.stderr)
        return 2
    found = measure(args.root)
    if not found:
        print("function_lengths: ctags found no function (is it universal-ctags?)", file=sys.stderr)
        return 2
    print(f"the {args.show} longest of {len(found)} functions (limit {args.limit} lines):")
    for length, name, path in found[:args.show]:
        print(f"  {length:4d}  {name}  {path}")
    over = [f for f in found if f[0] > args.limit]
    for length, name, path in over:
        print(f"function_lengths: {path}: {name} is {length} lines (limit {args.limit})")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
