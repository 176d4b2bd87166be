#!/bin/sh
# The region-of-attraction certificate of `awquad design --antiwindup regional` flown from 1000
# seeded points inside it (saturated linear loop and nonlinear loop), and how far beyond it the
# nonlinear loop still converges (40 boundary directions), with and without the anti-windup
# gain. The numbers of docs/design.md, section 6.3. About 40 s per design on one core.
#   bench/regional_region.sh [path/to/awquad] [scenario.toml]
set -eu
AW=${1:-build/release/src/awquad/app/awquad}
SC=${2:-}
for mode in "" "--analysis"; do
  echo "== awquad design ${SC} --antiwindup regional ${mode} --simulate 1000 --conservatism 40"
  # shellcheck disable=SC2086
  "$AW" design ${SC} --antiwindup regional ${mode} --simulate 1000 --conservatism 40 |
    grep -E '^(Status|Certificate|Independent|Solve|Simulation|Conservatism)'
done
