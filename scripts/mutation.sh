#!/usr/bin/env bash
# Mutation testing of the verdict-critical modules (issue 34): mutmut over each target in its
# own copy of the tree (build/mutation/<target>/), judged by the target's own tests; writes
# results/mutation/report.json and report.md.
#   scripts/mutation.sh                 every target (about an hour on 2 cores)
#   scripts/mutation.sh rectangle stats only these targets (the others stay in the report)
#   scripts/mutation.sh --before ...    also score the tests as they were before issue 34
# Needs the dev extra (mutmut). tests/test_mutation_report.py checks that the report is
# current for the targets' sources; it does not run mutmut.
set -euo pipefail
cd "$(dirname "$0")/.."
exec nice -n 10 python scripts/mutation.py "$@"
