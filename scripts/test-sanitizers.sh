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
for sym in __asan_init __ubsan_handle; do
  if ! nm "$cli" | grep -q "$sym"; then
    echo "test-sanitizers: $cli has no $sym symbol: the build is not instrumented" >&2
    exit 1
  fi
done
ctest --preset asan-ubsan "$@"
