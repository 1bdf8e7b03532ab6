#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (the README's test command; CI calls it too).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
ctest --preset release
