#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + LeakSanitizer + UBSan (preset asan-ubsan).
# Any sanitizer report aborts the test that triggered it (-fno-sanitize-recover=all; LSan
# exits non-zero at process end), so the stage fails on the first report. Extra arguments go
# to ctest, e.g. ./scripts/test-sanitizers.sh -L control.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan
# Guard against a silently uninstrumented build (e.g. a preset edit dropping the flags):
# the CLI the app tests spawn must carry the ASan and UBSan runtimes.
cli=build/asan-ubsan/src/awquad/app/awquad
# (nm's output is captured first: with pipefail, `nm | grep -q` fails when grep exits early.)
symbols=$(nm "$cli")
for sym in __asan_init __ubsan_handle; do
  if ! grep -q "$sym" <<<"$symbols"; then
    echo "test-sanitizers: $cli has no $sym symbol: the build is not instrumented" >&2
    exit 1
  fi
done
ctest --preset asan-ubsan "$@"
