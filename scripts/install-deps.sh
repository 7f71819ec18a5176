#!/usr/bin/env bash
# Install what the build needs from Debian 12 packages (run as root). Idempotent: it installs
# only what is missing, and runs apt-get update only then.
#   install-deps.sh             the build and the default test suite
#   install-deps.sh --scenario  also what the scenario suite's viewer tests use: headless Chromium
#                               (replay.html), Xvfb + xwd (Simbody's Visualizer), python3
set -euo pipefail
PACKAGES=(
  build-essential cmake git pkg-config python3
  libsimbody-dev libsundials-dev libeigen3-dev liburdfdom-dev libceres-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libalglib-dev
  libmujoco-dev  # the independent engine of tests/test_mujoco_peer.cpp
  clang  # the libFuzzer harnesses (preset fuzz, scripts/fuzz.sh)
)
for arg in "$@"; do
  case "$arg" in
    --scenario) PACKAGES+=(chromium xvfb xauth x11-apps) ;;
    *) echo "install-deps: unknown option $arg (known: --scenario)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#PACKAGES[@]} packages present"
fi
