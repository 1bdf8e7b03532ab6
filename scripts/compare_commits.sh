#!/usr/bin/env bash
# Times benchmarks of an earlier commit against this tree's build, run alternately: this
# 2-core virtual machine switches between a fast and a slow state (about 1.5-1.6x) within
# minutes, so only runs taken side by side compare (docs/runtime.md, "Speed").
# Usage: bash scripts/compare_commits.sh BASE [ROUNDS] [-- MRAC_BENCH_ARGS...]
#   BASE: a commit (sha, tag, HEAD~1, ...), checked out as a worktree in build/compare/<sha>
#         and its mrac_bench built there (the whole library: about 10 minutes on 2 cores).
#   ROUNDS: how many times each side runs (default 3); the side that runs first alternates.
#   MRAC_BENCH_ARGS: passed to both sides (default --benchmark_filter=paper_mrac_10s_rtol1e6).
# Prints, per round and side, each benchmark's mean over three repetitions and its counters.
# This tree's side is build/release/bench/mrac_bench as it is: build it first. Each side reads
# its own commit's data/ (the designs are compiled in as MRAC_SOURCE_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: bash scripts/compare_commits.sh BASE [ROUNDS] [-- MRAC_BENCH_ARGS...]"
[ $# -ge 1 ] || { echo "$usage" >&2; exit 2; }
sha=$(git rev-parse --verify --quiet "$1^{commit}") || { echo "compare_commits.sh: '$1' is no commit" >&2; exit 2; }
shift
rounds=3
if [ $# -gt 0 ] && [ "$1" != "--" ]; then rounds=$1; shift; fi
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "compare_commits.sh: ROUNDS must be a positive integer, got '$rounds' ($usage)" >&2; exit 2; }
if [ $# -gt 0 ]; then
  [ "$1" = "--" ] || { echo "compare_commits.sh: expected -- before the benchmark's arguments ($usage)" >&2; exit 2; }
  shift
fi
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--benchmark_filter=paper_mrac_10s_rtol1e6)
head_bench=build/release/bench/mrac_bench
[ -x "$head_bench" ] || { echo "compare_commits.sh: build this tree first ($head_bench is missing)" >&2; exit 2; }

base_dir=build/compare/${sha:0:12}
git worktree prune
if [ ! -d "$base_dir" ]; then
  mkdir -p build/compare
  git worktree add --detach "$base_dir" "$sha" >/dev/null 2>&1
fi
if [ "$(git -C "$base_dir" rev-parse HEAD)" != "$sha" ] || [ -n "$(git -C "$base_dir" status --porcelain --untracked-files=no)" ]; then
  echo "compare_commits.sh: $base_dir is not a clean checkout of ${sha:0:12}; remove it (git worktree remove --force $base_dir)" >&2
  exit 2
fi
(cd "$base_dir" && cmake --preset release >/dev/null && cmake --build build/release --target mrac_bench -j2 >/dev/null)
base_bench=$base_dir/build/release/bench/mrac_bench

log=$(mktemp)
trap 'rm -f "$log"' EXIT
run() {  # $1: label, $2: binary; prints "label name mean unit counters..."
  local out
  if ! out=$("$2" "${args[@]}" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>"$log"); then
    echo "compare_commits.sh: $1's mrac_bench failed:" >&2
    cat "$log" >&2
    exit 1
  fi
  out=$(awk -v label="$1" '$1 ~ /_mean$/ {
      sub(/_mean$/, "", $1); line = sprintf("%-6s %-58s %s %s", label, $1, $2, $3)
      for (i = 7; i <= NF; ++i) line = line " " $i
      print line }' <<<"$out")
  if [ -z "$out" ]; then
    echo "compare_commits.sh: $1's mrac_bench ran no benchmark (${args[*]}):" >&2
    cat "$log" >&2
    exit 1
  fi
  echo "$out"
}
changed=$(git status --porcelain -- src bench data apps CMakeLists.txt cmake | head -1)
echo "base: ${sha:0:12} ($base_bench), head: this tree ($(git rev-parse --short HEAD)${changed:+, with uncommitted changes})"
for ((r = 1; r <= rounds; ++r)); do
  echo "round $r ($(date +%H:%M:%S))"
  if ((r % 2)); then
    run base "$base_bench"
    run head "$head_bench"
  else
    run head "$head_bench"
    run base "$base_bench"
  fi
done
