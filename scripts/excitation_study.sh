#!/usr/bin/env bash
# Closing the loop on the real two-link arm (docs/excitation.md): design the excitation, play it
# and trajectory_02's own motion under computed torque on the identified model with the logs'
# noise, identify from both simulated logs. Then the same plays and fits under the noise seeds
# 1 to 6 (the shipped files use 5), each in runs/excite_seeds/s<seed>/: one realization's errors
# are not the design's. Outputs in runs/ (or $MRAC_RUNS).
# Usage: bash scripts/excitation_study.sh   (after a build: build/release/mrac)
set -euo pipefail
cd "$(dirname "$0")/.."
M=${MRAC:-build/release/mrac}
R=${MRAC_RUNS:-runs}
E=data/examples/excitation
mkdir -p "$R"
R=$(cd "$R" && pwd)
export MRAC_RUNS=$R
"$M" excite "$E/excite_double_pendulum.json" --out "$R/excite_dp"
"$M" simulate "$E/play_designed.json" --out "$R/play_designed"
"$M" simulate "$E/play_trajectory_02.json" --out "$R/play_trajectory_02"
"$M" identify "$E/identify_designed.json" --out "$R/id_designed"
"$M" identify "$E/identify_trajectory_02.json" --out "$R/id_trajectory_02"
V=$R/variants/excite_seeds
mkdir -p "$V"
for seed in 1 2 3 4 5 6; do
  S=$R/excite_seeds/s$seed
  mkdir -p "$S/excite_dp"
  cp "$R/excite_dp/trajectory.csv" "$R/excite_dp/log_0_trajectory_02.csv" "$S/excite_dp/"
  for motion in designed trajectory_02; do
    sed "s/\"seed\": 5/\"seed\": $seed/" "$E/play_$motion.json" > "$V/play_${motion}_s$seed.json"
    [ "$seed" = 5 ] || ! cmp -s "$E/play_$motion.json" "$V/play_${motion}_s$seed.json"
    MRAC_RUNS=$S "$M" simulate "$V/play_${motion}_s$seed.json" --out "$S/play_$motion" > /dev/null
    MRAC_RUNS=$S "$M" identify "$E/identify_$motion.json" --out "$S/id_$motion" > /dev/null 2> "$S/identify_$motion.err" ||
      { cat "$S/identify_$motion.err" >&2; exit 1; }
  done
done
echo "Results: $R/excite_dp/report.md, $R/id_designed/report.md, $R/id_trajectory_02/report.md; noise seeds 1-6 in $R/excite_seeds"
