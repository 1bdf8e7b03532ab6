#!/usr/bin/env bash
# Closing the loop on the real two-link arm (docs/excitation.md): design the excitation, play it
# and trajectory_02's own motion under computed torque on the identified model with the logs'
# noise, identify from both simulated logs. Outputs in runs/ (or $MRAC_RUNS).
# Usage: bash scripts/excitation_study.sh   (after a build: build/release/mrac)
set -euo pipefail
cd "$(dirname "$0")/.."
M=${MRAC:-build/release/mrac}
R=${MRAC_RUNS:-runs}
E=data/examples/excitation
mkdir -p "$R"
export MRAC_RUNS=$(cd "$R" && pwd)
"$M" excite "$E/excite_double_pendulum.json" --out "$R/excite_dp"
"$M" simulate "$E/play_designed.json" --out "$R/play_designed"
"$M" simulate "$E/play_trajectory_02.json" --out "$R/play_trajectory_02"
"$M" identify "$E/identify_designed.json" --out "$R/id_designed"
"$M" identify "$E/identify_trajectory_02.json" --out "$R/id_trajectory_02"
echo "Results: $R/excite_dp/report.md, $R/id_designed/report.md, $R/id_trajectory_02/report.md"
