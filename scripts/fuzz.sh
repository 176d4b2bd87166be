#!/usr/bin/env bash
# Fuzzes the scenario parser and validator with libFuzzer (clang, ASan + UBSan) for a bounded
# time: scripts/fuzz.sh [SECONDS] (default 60). Fails on any crash, leak or sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
./scripts/install-deps.sh
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
./build/fuzz/fuzz/scenario_fuzzer -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=4096 \
  -print_final_stats=1 "$work" fuzz/corpus tests/app/bad_scenarios scenarios
# Seeds: fuzz/corpus (extra seeds), the malformed-scenario corpus of the CLI tests and the
# shipped scenarios; libFuzzer writes new inputs only to the first directory ($work).
