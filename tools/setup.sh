#!/usr/bin/env bash
# Installs exactly the Debian 12 packages that build, test and cross-build yawscan.
# Idempotent: packages already present are left alone; run as root (or through sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # libraries (see docs/architecture.md "Dependencies")
  libeigen3-dev libexpected-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libsystemd-dev libreaderwriterqueue-dev libcli11-dev nlohmann-json3-dev
  libmodbus-dev libgpiod-dev libpng-dev zlib1g-dev libnanoflann-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # fuzzing and sanitizers (clang's libFuzzer runtime)
  clang libclang-rt-14-dev
  # service checks (systemd-analyze), jitter reference (cyclictest), aarch64 cross build + emulator
  systemd rt-tests g++-aarch64-linux-gnu qemu-user file
  # kernel HIL in a VM (tests/kernel/run.sh: Debian's kernel, gpio-sim built for it, busybox init)
  qemu-system-x86 busybox-static kmod cpio xz-utils
  # formatting check
  clang-format
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
