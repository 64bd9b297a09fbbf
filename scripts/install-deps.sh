#!/usr/bin/env bash
# Installs, from Debian's archive, every package the build, the tests and the demo need,
# skipping those already present. Run as root (or with sudo available). Idempotent.
set -euo pipefail

PKGS=(
  build-essential cmake
  libcli11-dev          # command line
  nlohmann-json3-dev    # model files
  libfmt-dev            # formatting
  libeigen3-dev         # small dense solves (junction Newton)
  libtbb-dev            # task parallelism
  libhdf5-dev           # bulk results
  libyaml-cpp-dev       # openBF model import
  libgtest-dev libgmock-dev   # tests
  libbenchmark-dev      # kernels' benchmarks
  python3 python3-yaml  # model generation script, openBF YAML reading in tests
  time                  # bench/whole_body.sh: peak resident memory
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} Debian packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
