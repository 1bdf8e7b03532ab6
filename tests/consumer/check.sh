#!/usr/bin/env bash
# cmake --install of the build tree into a scratch prefix, then a consumer project configured,
# built and run against it alone (CMAKE_PREFIX_PATH = the prefix). Args: build dir, mrac binary,
# then options for the consumer's configure (the build's compiler and flags).
set -euo pipefail
build="$1"; mrac="$2"; shift 2; here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
test -f "$work/prefix/include/mrac/runtime/runtime.h"
test -f "$work/prefix/lib/cmake/mrac/mracConfig.cmake"
cmake -S "$here" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$work/consumer" >/dev/null
# The paper's design sampled at 1 kHz (sed, not a script language: CI machines have only what
# scripts/setup.sh installs).
sed 's/"duration": 10,/"duration": 10, "sampling_period": 0.001,/' "$here/../../data/paper/mrac.json" > "$work/design.json"
grep -q '"sampling_period": 0.001' "$work/design.json"
"$mrac" export "$work/design.json" --out "$work/export" 2>/dev/null
"$work/consumer/consumer" "$work/export/runtime.txt"
# Built for this CPU (-march=native: AVX where it has it), as robot code often is: Eigen's
# alignment must agree with the library's (it crashed in ~RuntimeParameters before).
# Not in a sanitized build: its allocator is Eigen's own on both sides (docs/runtime.md).
if [[ "$*" != *-fsanitize=* ]]; then
  native=(-DCMAKE_CXX_FLAGS=-march=native)
  for arg in "$@"; do
    case "$arg" in
      -DCMAKE_CXX_FLAGS=*) native=("$arg -march=native") ;;  # the build's flags, and this CPU's
    esac
  done
  for arg in "$@"; do
    case "$arg" in -DCMAKE_CXX_FLAGS=*) ;; *) native+=("$arg") ;; esac
  done
  cmake -S "$here" -B "$work/native" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release "${native[@]}" >/dev/null
  cmake --build "$work/native" >/dev/null
  "$work/native/consumer" "$work/export/runtime.txt"
fi
# The toolkit: a project linking mrac::toolkit simulates the same design and prints the errors
# `mrac simulate` prints.
cmake -S "$here/toolkit" -B "$work/toolkit" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$work/toolkit" >/dev/null
"$work/toolkit/toolkit_consumer" "$work/design.json" 2>/dev/null > "$work/consumer.txt"
"$mrac" simulate "$work/design.json" --out "$work/sim" 2>&1 | grep 'max |e|' | sed 's/, rms.*//' > "$work/mrac.txt"
test -s "$work/consumer.txt"
diff "$work/consumer.txt" "$work/mrac.txt"
echo "toolkit consumer: $(tr '\n' ' ' < "$work/consumer.txt")"
