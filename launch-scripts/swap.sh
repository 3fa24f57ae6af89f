#!/usr/bin/env bash
# One swap: `launcher/mader run` with the same arguments (`launcher/mader run --help`;
# docs/launcher.md). Runs it with Debian's python3 when there is one.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
exec "$py" "$root/launcher/mader" run "$@"
