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
python3 - "$here/../../data/paper/mrac.json" "$work/design.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["scenario"]["sampling_period"] = 0.001
json.dump(d, open(sys.argv[2], "w"))
PY
"$mrac" export "$work/design.json" --out "$work/export" 2>/dev/null
"$work/consumer/consumer" "$work/export/runtime.txt"
