#!/usr/bin/env bash
# Installs every Debian 12 package graspd needs to build, test, fuzz and benchmark. Idempotent; run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libusb-1.0-0-dev libhidapi-dev libasio-dev liburing-dev
  libprotobuf-dev protobuf-compiler python3 python3-protobuf
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libtomlplusplus-dev libcli11-dev libnanoflann-dev
  clang-14 libclang-rt-14-dev
  libmosquitto-dev mosquitto mosquitto-clients
  systemd udev iproute2 procps assimp-testmodels libxdf-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages (${missing[*]}); run as root to install them" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
echo "setup: all ${#packages[@]} packages present"
