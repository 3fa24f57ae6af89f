"""`mader COMMAND ...`: the one entry point of the launcher.

Conventions shared by every command (and by the C++ programs): `--help` prints the usage and
exits 0, bad usage prints one line saying what is wrong and exits 2, and the same thing has the
same flag name everywhere (--out DIR, --runs K, --seed S, --rate R, --only CELLS, --list)."""
import argparse
import importlib
import sys

# The commands, each a module of this package with register(subparsers).
COMMANDS = ("run", "sweep", "credentials", "plots", "bench", "tsan")


class CommandParser(argparse.ArgumentParser):
    """Every command's parser: its description and epilog printed as written, and no
    abbreviated flags (a flag is its whole name, as in the C++ programs)."""

    def __init__(self, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(**kwargs)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="mader", description="Runs mader-dds experiments: one swap, or sweeps of cells.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                parser_class=CommandParser)
    for name in COMMANDS:
        importlib.import_module(f"mader_launch.{name}").register(sub)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"mader {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
