#!/usr/bin/env bash
# run-in-guest.sh itself: the command runs in the guest (PKM_GUEST=1, AF_CAN present), its
# output and exit code come back; a timeout is exit 124. Exit 77 where the guest cannot start.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1
"$here/run-in-guest.sh" --timeout 300 --out "$out" -- \
  sh -c 'echo "in-guest:$PKM_GUEST can:$(cat /proc/net/protocols | grep -c "^CAN_RAW")"; exit 7' \
  >"$out.log" 2>&1
rc=$?
cat "$out.log"
[ "$rc" -ne 77 ] || exit 77
[ "$rc" -eq 7 ] || { echo "FAIL: exit code $rc, 7 expected"; exit 1; }
grep -q "^in-guest:1 can:1$" "$out.log" || { echo "FAIL: no output from the guest"; exit 1; }
"$here/run-in-guest.sh" --timeout 1 --out "$out" -- sleep 30 >/dev/null 2>&1
rc=$?
[ "$rc" -eq 124 ] || { echo "FAIL: a command over its timeout exited $rc, 124 expected"; exit 1; }
echo "PASS: exit code 7 and output back from the guest, timeout is 124"
