#!/usr/bin/env bash
# Reruns the figures quoted in README.md and docs/*.md from their commands (docs/figures.tsv)
# and compares each with the number written in the doc, the expensive runs included (the
# paper's tuning, about 3 min; the 7-joint excitation, about 1.5 min; ...). The test suite
# reruns only the cheap ones (tests/docs/figures_test.cpp).
# Usage: bash scripts/figures.sh [RUN ...]   RUN: a run name of docs/figures.tsv (default: all)
#        MRAC_FIGURES_VERBOSE=1 prints every figure beside its command's value.
# Needs a build of mrac and mrac_tests (build/release; MRAC_TESTS names another test binary).
set -euo pipefail
cd "$(dirname "$0")/.."
T=${MRAC_TESTS:-build/release/tests/mrac_tests}
filter='DocsFigures.*:Docs/DocsFiguresRun.*'
if [ $# -gt 0 ]; then
  filter=DocsFigures.*
  for run in "$@"; do filter="$filter:Docs/DocsFiguresRun.QuotedFiguresHold/$run"; done
fi
MRAC_FIGURES=all exec "$T" --gtest_filter="$filter"
