#!/usr/bin/env bash
# Sets up, builds and runs the main job: the paper's example end to end.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target mrac
build/release/mrac synth data/paper/mrac.json
build/release/mrac reproduce --out runs/paper
echo "Figures 1-4 and report.md in runs/paper/"
