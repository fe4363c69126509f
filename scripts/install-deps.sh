#!/usr/bin/env bash
# Installs what hexapose needs from Debian 12 packages, only what is missing (idempotent).
# Run as root (or with sudo). Called by scripts/run-main.sh and scripts/run-tests.sh.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libceres-dev libsundials-dev libgeographiclib-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev clang-format
  python3 python3-numpy python3-matplotlib python3-dev python3-pytest pybind11-dev nlohmann-json3-dev
  libfccp-dev
  clang libclang-rt-14-dev libfuzzer-14-dev linuxcnc-uspace-dev
)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
