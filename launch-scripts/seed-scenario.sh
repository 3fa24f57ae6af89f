#!/usr/bin/env bash
# Writes a copy of a scenario file with another seed (docs/scenarios.md: `seed` drives
# obstacles.random), so that the runs of one scenario can each draw their own world:
#   seed-scenario.sh SRC.yaml SEED DST.yaml
# The copy keeps the original's name (its stem when it has no `name:`), and a relative
# `octomap:` path is made absolute (it is relative to the original's folder). The copy is
# validated with mader-scenario --check when that is built. Exit 2 on bad arguments, 1 when the
# copy is not a valid scenario.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
(($# == 3)) || { echo "usage: seed-scenario.sh SRC.yaml SEED DST.yaml" >&2; exit 2; }
src="$1" seed="$2" dst="$3"
[[ -f "$src" ]] || { echo "seed-scenario.sh: no scenario file '$src'" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] && ((${#seed} <= 10 && 10#$seed <= 4294967295)) ||
  { echo "seed-scenario.sh: the seed must be an integer in [0, 4294967295], not '$seed'" >&2; exit 2; }
src_dir="$(cd "$(dirname "$src")" && pwd)"
[[ "$(cd "$(dirname "$dst")" 2>/dev/null && pwd)/$(basename "$dst")" != "$src_dir/$(basename "$src")" ]] ||
  { echo "seed-scenario.sh: the copy would overwrite '$src'" >&2; exit 2; }
stem="$(basename "$src")"
stem="${stem%.*}"
tmp="$dst.tmp.$$"
trap 'rm -f "$tmp"' EXIT
# Top-level keys start in column 0; `seed:` is replaced (or added), `name:` added if missing.
awk -v seed="$((10#$seed))" -v stem="$stem" '
  /^seed:/ { print "seed: " seed; seeded = 1; next }
  /^name:/ { named = 1 }
  { print }
  END {
    if (!seeded) print "seed: " seed
    if (!named) print "name: " stem
  }' "$src" |
  sed -E "s#^([[:space:]]*octomap:[[:space:]]*)(\"?)([^/\"[:space:]][^\"[:space:]]*)#\1\2$src_dir/\3#" > "$tmp"
if [[ -x "$root/build/scenario/mader-scenario" ]]; then
  "$root/build/scenario/mader-scenario" --check "$tmp" >/dev/null ||
    { echo "seed-scenario.sh: the copy of '$src' with seed $seed is not a valid scenario" >&2; exit 1; }
fi
mv "$tmp" "$dst"
