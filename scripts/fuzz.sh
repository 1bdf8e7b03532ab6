#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang++-14 in build/fuzz and runs each for
# $FUZZ_SECONDS (default 60) on a seed corpus: the good designs in data/ and the bad corpus in
# tests/data/bad/ (design target), the shipped logs and the corpus logs (CSV target).
# Exit status 1 when a target crashes; the reproducer is in build/fuzz/artifacts/.
# Needs the Debian packages clang-14 and libclang-rt-14-dev. See docs/reliability.md.
#
#   bash scripts/fuzz.sh                     # both targets, 60 s each
#   FUZZ_SECONDS=600 bash scripts/fuzz.sh    # longer
#   FUZZ_TARGETS=fuzz_csv bash scripts/fuzz.sh
#   FUZZ_BUILD_DIR=build/asan bash scripts/fuzz.sh   # the targets scripts/sanitize.sh built with clang
#   build/fuzz/fuzz/fuzz_design build/fuzz/artifacts/crash-...   # replay one input
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${FUZZ_SECONDS:-60}"
TARGETS="${FUZZ_TARGETS:-fuzz_design fuzz_csv}"
JOBS="${FUZZ_BUILD_JOBS:-$(nproc)}"
CXX="${FUZZ_CXX:-clang++-14}"
B=build/fuzz
if [ -n "${FUZZ_BUILD_DIR:-}" ]; then
  B="$FUZZ_BUILD_DIR"
  for t in $TARGETS; do
    [ -x "$B/fuzz/$t" ] && continue
    echo "fuzz: $B has no built $t (scripts/sanitize.sh builds it with clang); building build/fuzz" >&2
    B=build/fuzz
    break
  done
fi
# The library is instrumented for coverage (fuzzer-no-link) and checked by ASan and UBSan; the
# targets add -fsanitize=fuzzer (fuzz/CMakeLists.txt).
# EIGEN_MALLOC_ALREADY_ALIGNED: as in scripts/sanitize.sh (Eigen's allocator under ASan against
# the Debian Ceres library's).
FLAGS="-gline-tables-only -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
if [ "$B" = build/fuzz ]; then
  cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="" -DCMAKE_CXX_COMPILER="$CXX" \
    -DCMAKE_CXX_FLAGS="$FLAGS" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DMRAC_BUILD_FUZZ=ON -DMRAC_BUILD_TESTS=OFF -DMRAC_BUILD_BENCH=OFF >/dev/null
  cmake --build "$B" -j "$JOBS" --target $TARGETS
else
  echo "fuzz: using the targets built in $B" >&2
fi

# Seed corpora (regenerated each time; what the fuzzer finds goes to corpus/<target>/found).
rm -rf "$B/seeds" && mkdir -p "$B/seeds/fuzz_design" "$B/seeds/fuzz_csv" "$B/artifacts"
# Named after their path: designs in different folders share names (mrac.json).
find data tests/data/bad -name '*.json' -size -64k | while read -r f; do
  cp "$f" "$B/seeds/fuzz_design/$(echo "$f" | tr '/' '_')"
done
# Logs: the first 40 lines of each (the shipped ones are long; the structure is in the head),
# after the target's mode byte: strict (0) and with every log rule (15, lines 1 to 3).
for f in data/examples/*.csv tests/data/bad/*.csv; do
  for mode in 00 0f; do
    { printf "\\x$mode"; head -n 40 "$f"; } > "$B/seeds/fuzz_csv/$mode-$(basename "$f")"
  done
done

status=0
for t in $TARGETS; do
  dict=fuzz/design.dict; [ "$t" = fuzz_csv ] && dict=fuzz/csv.dict
  mkdir -p "$B/corpus/$t"
  echo "fuzz: $t for ${SECONDS_EACH} s" >&2
  # -rss_limit_mb: a single input using 2 GB is a finding; -timeout: one input taking 10 s too.
  if ! "$B/fuzz/$t" "$B/corpus/$t" "$B/seeds/$t" -dict="$dict" -max_total_time="$SECONDS_EACH" \
      -max_len=8192 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$B/artifacts/$t-" >"$B/$t.log" 2>&1; then
    status=1
    echo "fuzz: $t FOUND A CRASH; see $B/$t.log and $B/artifacts/" >&2
    grep -E "ERROR|SUMMARY|Test unit written" "$B/$t.log" | head -20 >&2 || true
  fi
  runs=$(grep -E "^stat::number_of_executed_units" "$B/$t.log" | awk '{print $2}' || true)
  rate=$(grep -E "^stat::average_exec_per_sec" "$B/$t.log" | awk '{print $2}' || true)
  echo "fuzz: $t: ${runs:-?} inputs, ${rate:-?} exec/s, corpus $(ls "$B/corpus/$t" | wc -l) files" >&2
done
exit $status
