#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer in build/asan and runs
# it with ctest. Any sanitizer report aborts the process (-fno-sanitize-recover=all), so a finding
# is a failing test. See docs/reliability.md.
#
#   bash scripts/sanitize.sh              # configure, build, run every test
#   CXX=g++ bash scripts/sanitize.sh      # with GCC instead of clang++-14
#   SANITIZE_JOBS=1 bash scripts/sanitize.sh
#
# With clang++-14 (the default when it is installed) the same tree also builds the libFuzzer
# targets: the library carries libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link),
# which the tests do not notice, and scripts/fuzz.sh runs them from here with
# FUZZ_BUILD_DIR=build/asan instead of building the whole library a third time (CI does this:
# docs/reliability.md, "CI's time").
#
# Tests excluded here (a regular expression on ctest names, documented in docs/reliability.md):
# the long/large runs ReliabilityLong.*, and the chain tutorial's shell blocks
# (ReliabilityTutorialChain.*: 346 s on CI under ASan, against 18 s unsanitized). They run
# unsanitized in build/release; under ASan they take minutes. The tutorial's commands (chain
# simulation, identification, model, MRAC) still run sanitized, once each, in
# DocsFiguresRun.QuotedFiguresHold/tutorial_chain. Override with SANITIZE_EXCLUDE (an empty value
# excludes nothing). The real-arm identification skips itself without its data.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${CXX:-}" ]; then
  if command -v clang++-14 >/dev/null; then CXX=clang++-14; else CXX=g++; fi
fi
JOBS="${SANITIZE_JOBS:-$(nproc)}"
EXCLUDE="${SANITIZE_EXCLUDE-ReliabilityLong\.|ReliabilityTutorialChain\.}"
# Debug keeps assertions (Eigen index checks) on; -O1 keeps the run time bearable. -g1: line
# tables and function names, all a sanitizer's stack trace prints (no local variables). It did not
# make the CI build measurably faster (1172 s against 1184 s with -g, docs/reliability.md).
# Under AddressSanitizer Eigen switches to its own aligned allocator (Memory.h tests
# __SANITIZE_ADDRESS__), while the Debian libceres.a that gets linked in was built with malloc:
# one Eigen template instantiated both ways allocates in one and frees in the other (an ASan
# bad-free in Ceres' dense covariance for 48 and more parameters). ASan's malloc is 16-byte
# aligned, which is all Eigen needs without AVX, so the plain allocator is used everywhere.
FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
FUZZ=OFF
TARGETS="mrac mrac_tests"
if "$CXX" --version | grep -q clang; then
  FUZZ=ON
  FLAGS="$FLAGS -fsanitize=fuzzer-no-link"
  TARGETS="$TARGETS fuzz_design fuzz_csv"
fi
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DCMAKE_CXX_COMPILER="$CXX" \
  -DCMAKE_CXX_FLAGS="$FLAGS" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DMRAC_BUILD_BENCH=OFF -DMRAC_BUILD_FUZZ=$FUZZ >/dev/null
echo "sanitize: $CXX, targets $TARGETS" >&2
cmake --build build/asan -j "$JOBS" --target $TARGETS
# halt_on_error: the first report ends the process; detect_leaks: leaks are findings too.
# Both the test binary and the mrac processes it starts inherit these.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
if [ -n "$EXCLUDE" ]; then
  ctest --test-dir build/asan --output-on-failure -j "$JOBS" -E "$EXCLUDE"
else
  ctest --test-dir build/asan --output-on-failure -j "$JOBS"
fi
