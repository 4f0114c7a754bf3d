#!/usr/bin/env bash
# Install the Debian packages this project needs (only the missing ones).
# Usage: scripts/install_deps.sh        (as root, or with sudo available)
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtoml11-dev libcli11-dev
  libdeal.ii-dev
  iproute2
  clang-14 libfuzzer-14-dev libomp-14-dev
  python3 python3-numpy python3-matplotlib python3-h5py
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "fsi: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "fsi: error: packages missing (${missing[*]}) and not root and no sudo; install them by hand." >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update -qq; then
  echo "fsi: error: 'apt-get update' failed; check the network access to the Debian mirrors." >&2
  exit 1
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; then
  echo "fsi: error: could not install: ${missing[*]}" >&2
  exit 1
fi
