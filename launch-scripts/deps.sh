#!/usr/bin/env bash
# Installs the Debian packages the project builds with, when run as root and something is
# missing. Run by build.sh (and so by test.sh and demo.sh). The launcher (launcher/mader) is
# Debian's Python with python3-yaml and python3-matplotlib (mader plots).
set -euo pipefail

MADER_PACKAGES=(
  build-essential cmake pkg-config
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libnlopt-cxx-dev libnlopt-dev libglpk-dev liboctomap-dev libqhull-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev
  libnetfilter-queue-dev iptables iproute2
  openssl  # the credentials of secure runs (mader credentials, docs/security.md)
  chromium  # the replay page's browser test (tests/integration/replay_browser.sh)
  python3 python3-yaml python3-matplotlib  # the launcher (docs/launcher.md) and its figures
  nodejs universal-ctags  # run.mcap's read-back test (tests/mcap); function lengths (tests/style)
)

missing=()
for p in "${MADER_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# npm (tests/mcap's MCAP reader): Debian's, unless a nodejs that brings its own npm is there.
command -v npm >/dev/null 2>&1 || missing+=(npm)

if ((${#missing[@]} > 0)); then
  if [[ $(id -u) -eq 0 ]]; then
    echo "deps: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${missing[@]}"
  else
    echo "deps: missing packages: ${missing[*]}" >&2
    echo "deps: run as root, or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
