#!/usr/bin/env bash
# Installs every Debian package actseq needs. Idempotent and non-interactive.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang clang-format clang-tidy libclang-rt-14-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libopencv-dev libpugixml-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libtbb-dev libnanoflann-dev libpng-dev
  libtorch-dev libgloo-dev python3-torch libopenblas0-pthread
  sumo sumo-tools
  python3-matplotlib python3-sklearn python3-numpy gnuplot-nox
  pybind11-dev python3-pybind11
)
# shellcheck source=scripts/lib/apt_install.sh
source "$(dirname "$0")/lib/apt_install.sh"
install_missing "${packages[@]}"
