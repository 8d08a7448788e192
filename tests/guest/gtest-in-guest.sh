#!/usr/bin/env bash
# Runs a gtest binary's FILTER inside the guest (run-in-guest.sh) and passes only when exactly
# COUNT tests ran and passed there: a test skipped in the guest (no AF_CAN, no vcan0) is a
# failure here, not a pass. Exit 77 (ctest: skipped) only where the guest cannot start.
#   gtest-in-guest.sh BINARY FILTER COUNT OUT_DIR
set -uo pipefail
[ $# -eq 4 ] || { echo "usage: gtest-in-guest.sh BINARY FILTER COUNT OUT_DIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
log="$4/gtest.log"
mkdir -p "$4"
"$here/run-in-guest.sh" --timeout 300 --out "$4" -- "$1" "--gtest_filter=$2" --gtest_color=no >"$log" 2>&1
rc=$?
cat "$log"
[ "$rc" -ne 77 ] || exit 77
[ "$rc" -eq 0 ] || { echo "FAIL: the tests exited with $rc in the guest"; exit 1; }
if grep -q '^\[  SKIPPED \]' "$log"; then echo "FAIL: tests skipped in the guest"; exit 1; fi
grep -q "^\[  PASSED  \] $3 test" "$log" || { echo "FAIL: not $3 tests passed in the guest"; exit 1; }
echo "PASS: $3 tests of $2 ran and passed in the guest"
