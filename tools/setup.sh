#!/usr/bin/env bash
# Installs what quicksand needs on Debian 12 (run as root or with sudo).
# Extra package names given as arguments are installed too (tools/fuzz.sh: clang).
set -euo pipefail
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
PACKAGES=(
  build-essential cmake g++ libeigen3-dev libhdf5-dev nlohmann-json3-dev libgtest-dev libomp-dev
  python3 python3-h5py python3-pandas python3-matplotlib python3-yaml python3-jsonschema python3-pytest
  python3-venv python3-pip python3-setuptools python3-wheel
  snakemake hdf5-tools
  "$@"
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi
