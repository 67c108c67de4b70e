#!/usr/bin/env bash
# Installs the Debian 12 packages twinspin builds with, if any is missing.
# Usage: tools/install-deps.sh        (uses sudo when not run as root)
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  cyclonedds-dev cyclonedds-tools iceoryx libiceoryx-binding-c-dev
  libgpiod-dev libsystemd-dev systemd iproute2
  clang libclang-rt-14-dev ninja-build  # tools/sanitize.sh and tools/fuzz.sh: the sanitizer and libFuzzer trees
  openssl
  python3-numpy python3-matplotlib  # tools/twinspin-plot
  libgps-dev gpsd gpsd-clients  # gnss.source: gpsd; the tests run a real gpsd under gpsfake (gpsd-clients)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
