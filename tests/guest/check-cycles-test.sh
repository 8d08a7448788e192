#!/usr/bin/env bash
# check-cycles.awk can fail: a log built here by hand (start-up and three cycles of nodes 1..3,
# as a CANopen master and its drives put them on the bus) passes, and each corruption of it
# fails with its reason.
#   check-cycles-test.sh CHECK_CYCLES_AWK
set -uo pipefail
awk_file=${1:?usage: check-cycles-test.sh CHECK_CYCLES_AWK}
t=0
line() { t=$((t + 1)); printf '(1700000000.%06d) vcan0 %s\n' "$t" "$1"; }
good() {
  line 701#00; line 702#00; line 703#00
  line 000#8000
  for n in 1 2 3; do line 60$n#4000100000000000; line 58$n#4300100092010200; done
  line 77F#05
  for n in 1 2 3; do line 000#010$n; done
  for c in 1 2 3; do
    for n in 1 2 3; do line 20$n#0F002800; done
    line 080#
    for n in 1 2 3; do line 18$n#3712A4F8FFFF2800; done
    line 701#05
  done
  line 000#8000
  line 081#3081110000000000
}
fails=0
expect() {  # expect pass|REASON-REGEX NAME LOG
  local want=$1 name=$2 out rc
  out=$(awk -v drives="1 2 3" -v min_cycles=3 -f "$awk_file" <<<"$3" 2>&1)
  rc=$?
  if [ "$want" = pass ]; then
    [ "$rc" -eq 0 ] && echo "ok   $name: $out" || { echo "FAIL $name: rejected: $out"; fails=$((fails + 1)); }
  else
    if [ "$rc" -ne 0 ] && grep -qE "$want" <<<"$out"; then
      echo "ok   $name: $out"
    else
      echo "FAIL $name: rc $rc, expected a failure matching '$want': $out"; fails=$((fails + 1))
    fi
  fi
}
expect pass "the good log" "$(good)"
# Order: the SYNC of cycle 2 before the RPDO of node 3 (the 2nd 203 swapped with the next SYNC).
expect "SYNC of cycle 2 before the RPDO of node 3" "SYNC before an RPDO" "$(good |
  awk '/ 203#/ && ++k == 2 { held = $0; next } held && / 080#/ { print; print held; held = ""; next } { print }')"
expect "cycle 2: RPDO of the next cycle before the TPDO of node 2" "a TPDO missing" "$(good |
  awk '/ 182#/ && ++k == 2 { next } { print }')"
expect "cycle 3: no TPDO of node 3" "the last TPDO missing" "$(good | awk '/ 183#/ && ++k == 3 { next } { print }')"
expect "not a frame of the drives" "a wrong COB-ID" "$(good | sed 's/ 183#/ 184#/')"
expect "second RPDO of node 1" "an RPDO twice" "$(good | awk '/ 201#/ && ++k == 1 { print } { print }')"
expect "TPDO of node 1 with 6 bytes" "a short TPDO" "$(good | sed 's/ 181#3712A4F8FFFF2800/ 181#3712A4F8FFFF/')"
expect "SDO or EMCY\\) in the cyclic phase" "an SDO while cyclic" "$(good |
  awk '/ 080#/ && ++k == 2 { print; sub(/080#/, "602#4041600000000000") } { print }')"
expect "RPDO before NMT start of node 2" "a drive not started" "$(good | awk '/ 000#0102/ { next } { print }')"
expect "RPDOs of a cycle without its SYNC" "cut after RPDOs" "$(good | awk '/ 080#/ && ++k == 3 { exit } { print }')"
expect "TPDO of node 1 before the SYNC of cycle 1" "no SYNC at all" "$(good | sed '/ 080#/d')"
expect "cycle 1: RPDO of the next cycle before the TPDO of node" "TPDOs after the next RPDO" "$(good |
  awk '/ 18[123]#/ && ++k <= 3 { held[k] = $0; next } k == 3 && / 201#/ && !done { print; done = 1; for (i = 1; i <= 3; i++) print held[i]; next } { print }')"
expect "fewer than 3" "too few cycles" "$(good | awk '/ 080#/ && ++k == 3 { exit } / 20[123]#/ && k == 2 { next } { print }')"
expect "candump dropped frames" "candump dropped frames" "$(good
  echo "DROPCOUNT: dropped 1 CAN frame on 'vcan0' socket (total drops 1)")"
expect "extended or remote" "a foreign frame" "$(echo '(1699999999.000001) vcan0 12345678#00'; good)"
[ "$fails" -eq 0 ] && echo "PASS: the checker passes the good log and fails every corruption" || exit 1
