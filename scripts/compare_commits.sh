#!/usr/bin/env bash
# Times benchmarks of an earlier commit against this tree's build, run alternately: this
# 2-core virtual machine switches between a fast and a slow state (about 1.6x) within minutes,
# so only runs taken side by side compare (docs/runtime.md, "Speed").
# Usage: bash scripts/compare_commits.sh BASE [ROUNDS] [-- MRAC_BENCH_ARGS...]
#   BASE: a commit (sha, tag, HEAD~1, ...), checked out as a worktree in build/compare/<sha>
#         and its mrac_bench built there (the whole library: about 10 minutes on 2 cores).
#   ROUNDS: how many times each side runs, alternately (default 3).
#   MRAC_BENCH_ARGS: passed to both sides (default --benchmark_filter=paper_mrac_10s_rtol1e6).
# This tree's side is build/release/bench/mrac_bench as it is: build it first. Each side reads
# its own commit's data/ (the designs are compiled in as MRAC_SOURCE_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: bash scripts/compare_commits.sh BASE [ROUNDS] [-- MRAC_BENCH_ARGS...]" >&2; exit 2; }
sha=$(git rev-parse --verify --quiet "$1^{commit}") || { echo "compare_commits.sh: '$1' is no commit" >&2; exit 2; }
shift
rounds=3
if [ $# -gt 0 ] && [ "$1" != "--" ]; then rounds=$1; shift; fi
[ "${1:-}" = "--" ] && shift
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--benchmark_filter=paper_mrac_10s_rtol1e6)
head_bench=build/release/bench/mrac_bench
[ -x "$head_bench" ] || { echo "compare_commits.sh: build this tree first ($head_bench is missing)" >&2; exit 2; }

base_dir=build/compare/${sha:0:12}
if [ ! -d "$base_dir" ]; then
  mkdir -p build/compare
  git worktree add --detach "$base_dir" "$sha" >/dev/null
fi
(cd "$base_dir" && cmake --preset release >/dev/null && cmake --build build/release --target mrac_bench -j2 >/dev/null)
base_bench=$base_dir/build/release/bench/mrac_bench

run() {  # $1: label, $2: binary; prints "label  name  mean"
  "$2" "${args[@]}" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>/dev/null |
    awk -v label="$1" '$1 ~ /_mean$/ { sub(/_mean$/, "", $1); printf "%-8s %-60s %s %s\n", label, $1, $2, $3 }'
}
echo "base: ${sha:0:12} ($base_bench), head: this tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src || echo ', modified'))"
for ((r = 1; r <= rounds; ++r)); do
  echo "round $r ($(date +%H:%M:%S))"
  run base "$base_bench"
  run head "$head_bench"
done
