"""The one reader of a run's report.json (written by mader-monitor; fields in docs/run-log.md).

Everything in the launcher that looks at a run's outcome reads it through load()."""
import json


class ReportError(Exception):
    """A report that is missing, not JSON, or not an object."""


def _reject_constant(name):
    raise ValueError(f"non-finite number {name}")


def load(path):
    """The report at `path` as a dict; ReportError says why it cannot be read."""
    try:
        with open(path, encoding="utf-8") as f:
            report = json.load(f, parse_constant=_reject_constant)
    except FileNotFoundError:
        raise ReportError(f"{path}: no such file") from None
    except (OSError, ValueError) as e:
        raise ReportError(f"{path}: {e}") from None
    if not isinstance(report, dict):
        raise ReportError(f"{path}: not a JSON object")
    return report
