#!/usr/bin/env bash
# Installs the Debian packages mrac-toolkit needs. Idempotent: quiet when all are present.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev          # linear algebra
  libnlopt-cxx-dev       # tuner (mrac tune)
  libceres-dev           # identification (mrac identify)
  nlohmann-json3-dev     # design files
  libgtest-dev           # tests
  libboost-dev           # Boost.Odeint and Boost.Random (header-only) for the simulator
  libcli11-dev           # command line
  libbenchmark-dev       # bench/
  gnuplot-nox            # plots (PNG and SVG, headless)
  liburdfdom-dev         # URDF robot descriptions
  libtinyxml2-dev        # XML syntax errors of URDF files with their line
  liborocos-kdl-dev      # KDL: test oracle and benchmark peer for chain dynamics
  libkdl-parser-dev      # KDL from URDF (tests and benchmarks)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
