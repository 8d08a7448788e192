#!/usr/bin/env bash
# The CAN layer on a real Linux CAN stack (vcan0), run inside the guest by run-in-guest.sh
# (tests/guest/CMakeLists.txt registers one ctest per scenario). pkm-drive-emulator and
# pkm-can-cycle (the drive gateway's CAN side, no DDS) as two processes on vcan0; candump
# (can-utils) logs the bus and check-cycles.awk judges the log alone.
#
#   can-scenarios.sh SCENARIO --gateway PKM_CAN_CYCLE --emulator PKM_DRIVE_EMULATOR \
#                    --config FILE --out DIR
#     cycle     start-up (NMT, SDO), enable, 300 cycles; the candump log checked frame by frame
#     foreign   the same while cangen puts 4000 frames of random extended IDs and of another
#               node (0x25) on the bus: every one of them dropped and counted by the gateway,
#               every cycle complete, no drive lost
#     linkdown  ip link set vcan0 down under the running gateway: every drive latched
#               unreachable with 0x8100 (bus, 0x00058100); link up: still latched (the drives'
#               heartbeats are back on the bus); the operator's reset (SIGUSR1): recovered
# DIR/SCENARIO/ keeps the logs (candump.log, gateway.log, emulator.log). Exit 0 when the
# scenario passed, 1 with the reason otherwise, 2 on a usage error.
set -euo pipefail

usage() {
  echo "usage: can-scenarios.sh cycle|foreign|linkdown --gateway BIN --emulator BIN --config FILE --out DIR" >&2
  exit 2
}
[ $# -ge 1 ] || usage
scenario=$1; shift
gateway="" emulator="" config="" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --gateway) gateway=$2; shift 2 ;;
    --emulator) emulator=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) usage ;;
  esac
done
[ -n "$gateway" ] && [ -n "$emulator" ] && [ -n "$config" ] && [ -n "$out" ] || usage
here=$(cd "$(dirname "$0")" && pwd)
keep="$out/$scenario"
rm -rf "$keep"
mkdir -p "$keep"
# The logs are written to tmpfs (the guest's /tmp) and copied to $keep at the end: candump
# writing to 9p under TCG falls behind, and its socket drops frames (check-cycles.awk fails on
# candump's DROPCOUNT lines).
dir=$(mktemp -d /tmp/pkm-can-"$scenario".XXXXXX)
# TCG runs the guest ~10x slower than the host, more on a loaded one: a 5 ms cycle, and every
# supervision timeout x5 (pkm-can-cycle --timeout-scale).
period_ms=${PKM_CAN_PERIOD_MS:-5}
scale=${PKM_CAN_TIMEOUT_SCALE:-5}

die() {
  echo "FAIL ($scenario): $*"
  for f in gateway.log emulator.log; do
    [ -s "$dir/$f" ] && { echo "----- $f (last 30 lines)"; tail -n 30 "$dir/$f"; }
  done
  exit 1
}
pids=()
cleanup() {
  for p in "${pids[@]-}"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  cp -r "$dir"/. "$keep"/ 2>/dev/null || true
}
trap cleanup EXIT

# Polls (the processes run on their own) until grep finds PATTERN in FILE or S seconds pass.
wait_for() {
  local file=$1 pattern=$2 s=$3 end=$(($(date +%s) + $3))
  while ! grep -qE "$pattern" "$file" 2>/dev/null; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.1
  done
}

ip link show vcan0 >/dev/null 2>&1 || die "no vcan0 here (run it through tests/guest/run-in-guest.sh)"
ip link set vcan0 up

candump -L -d -r 8388608 vcan0 >"$dir/candump.log" 2>"$dir/candump.err" &
pids+=($!)
# Marks on the bus (0x77E: a heartbeat of node 126, which the checker ignores): once candump
# logged one, it has logged every frame before it (the bus is a FIFO to each socket).
mark=0
bus_mark() {
  mark=$((mark + 1))
  local m
  m=$(printf '77E#%02X' "$mark")
  local end=$(($(date +%s) + 20))
  # Sent again until logged: candump may not have bound its socket yet at the first one.
  until cansend vcan0 "$m" && wait_for "$dir/candump.log" "$m\$" 1; do
    [ "$(date +%s)" -lt "$end" ] || die "candump did not log the mark $m"
  done
}
stop_candump() {
  bus_mark
  kill "${pids[0]}"; wait "${pids[0]}" 2>/dev/null || true
  # Bus order = the kernel's timestamp of each frame (when it entered the stack): with two
  # CPUs candump may read a TPDO before the SYNC it answers (run-in-guest.sh). Stable sort.
  mv "$dir/candump.log" "$dir/candump-read-order.log"
  sort -s -k1,1 "$dir/candump-read-order.log" >"$dir/candump.log"
}
"$emulator" --config "$config" --transport socketcan:vcan0 >"$dir/emulator.log" 2>&1 &
emu_pid=$!
pids+=($emu_pid)
bus_mark  # candump is up before the gateway starts
wait_for "$dir/emulator.log" "drives on socketcan:vcan0" 30 || die "the emulator did not start"

case "$scenario" in
  cycle)
    "$gateway" --config "$config" --transport socketcan:vcan0 --cycles 300 --period-ms "$period_ms" --timeout-scale "$scale" \
      >"$dir/gateway.log" 2>&1 || die "pkm-can-cycle exited with $?"
    stop_candump
    grep -q "summary cycles=300 complete=300 " "$dir/gateway.log" || die "not every cycle complete"
    grep -q "usable=3/3" "$dir/gateway.log" || die "a drive was lost"
    awk -v drives="1 2 3" -v min_cycles=300 -f "$here/check-cycles.awk" "$dir/candump.log" ||
      die "the bus log ($keep/candump.log) is not the gateway's cycle"
    ;;
  foreign)
    count=4000
    "$gateway" --config "$config" --transport socketcan:vcan0 --cycles 0 --period-ms "$period_ms" --timeout-scale "$scale" \
      >"$dir/gateway.log" 2>&1 &
    gw_pid=$!
    pids+=($gw_pid)
    wait_for "$dir/gateway.log" "^enabled at cycle" 60 || die "the drives were not enabled"
    before=$(sed -n 's/^enabled at cycle .* unknown_frames=\([0-9]*\)$/\1/p' "$dir/gateway.log")
    # Random extended IDs (no CANopen frame), and random lengths and data on the PDO, SDO and
    # EMCY identifiers of node 0x25, not one of the drives; 0.1 ms apart.
    cangen vcan0 -e -I r -L r -D r -g 0.1 -n $((count / 2)) &
    cg1=$!
    (for id in 1A5 225 5A5 0A5; do cangen vcan0 -I $id -L r -D r -g 0.4 -n $((count / 8)); done) &
    cg2=$!
    wait "$cg1" || die "cangen failed"
    wait "$cg2" || die "cangen failed"
    # The gateway's own count (a status line every 100 cycles) reaches what was sent.
    wait_for "$dir/gateway.log" "^status .* unknown_frames=$((before + count)) " 60 ||
      die "the gateway did not count $count dropped frames: $(grep '^status' "$dir/gateway.log" | tail -n 1)"
    kill "$gw_pid"; wait "$gw_pid" || die "pkm-can-cycle exited with $?"
    stop_candump
    summary=$(grep "^summary" "$dir/gateway.log") || die "no summary"
    echo "$summary"
    cycles=$(sed -n 's/.*summary cycles=\([0-9]*\).*/\1/p' <<<"$summary")
    complete=$(sed -n 's/.* complete=\([0-9]*\).*/\1/p' <<<"$summary")
    unknown=$(sed -n 's/.* unknown_frames=\([0-9]*\).*/\1/p' <<<"$summary")
    [ "$cycles" -gt 0 ] && [ "$complete" = "$cycles" ] || die "cycles $cycles, complete $complete"
    grep -q "usable=3/3" <<<"$summary" || die "a drive was lost"
    grep -q "missed_pdos=0 malformed_pdos=0" <<<"$summary" || die "TPDOs missed or malformed"
    logged=$(awk '{ split($3, f, "#") } length(f[1]) == 8 || f[1] ~ /^(1A5|225|5A5|0A5)$/' "$dir/candump.log" | wc -l)
    [ "$logged" -eq "$count" ] || die "candump saw $logged foreign frames, cangen sent $count"
    dropped=$((unknown - before))
    [ "$dropped" -eq "$count" ] || die "the gateway dropped $dropped foreign frames of $count"
    awk -v drives="1 2 3" -v min_cycles="$cycles" -v foreign=1 -f "$here/check-cycles.awk" \
      "$dir/candump.log" || die "the bus log ($keep/candump.log) is not the gateway's cycle"
    echo "foreign: $count frames sent by cangen, seen by candump, dropped and counted by the gateway"
    ;;
  linkdown)
    "$gateway" --config "$config" --transport socketcan:vcan0 --cycles 0 --period-ms "$period_ms" --timeout-scale "$scale" \
      >"$dir/gateway.log" 2>&1 &
    gw_pid=$!
    pids+=($gw_pid)
    wait_for "$dir/gateway.log" "^enabled at cycle" 60 || die "the drives were not enabled"
    ip link set vcan0 down
    for node in 1 2 3; do
      wait_for "$dir/gateway.log" "^health drive [0-9] node $node CAN bus-off code 0x00058100 " 20 ||
        die "node $node not latched unreachable (0x00058100) with vcan0 down"
    done
    grep -q "^event transport-failed" "$dir/gateway.log" || die "no transport-failed event"
    ip link set vcan0 up
    # The drives' heartbeats back on the bus (seen by a fresh candump): the link works again.
    timeout 20 candump -n 3 vcan0,701:7FF,702:7FF,703:7FF >"$dir/heartbeats.log" 2>&1 ||
      die "no heartbeat of the drives after vcan0 came back"
    marks=$(grep -c "^health" "$dir/gateway.log")
    # One more second of the drives' heartbeats (60 at 50 ms): the gateway hears them and
    # still keeps every drive latched.
    timeout 20 candump -n 60 vcan0,701:7FF,702:7FF,703:7FF >/dev/null 2>&1 ||
      die "the drives' heartbeats stopped"
    [ "$(grep -c "^health" "$dir/gateway.log")" -eq "$marks" ] || die "health changed without a reset"
    grep -q "^recovered" "$dir/gateway.log" && die "recovered without a reset"
    kill -USR1 "$gw_pid"
    wait_for "$dir/gateway.log" "^recovered at cycle" 30 || die "not recovered after the reset"
    kill "$gw_pid"; wait "$gw_pid" || die "pkm-can-cycle exited with $?"
    grep -q "usable=3/3" "$dir/gateway.log" || die "not every drive usable at the end"
    echo "linkdown: every drive latched 0x00058100 with vcan0 down, still latched with it up, recovered on reset"
    ;;
  *) usage ;;
esac
echo "PASS ($scenario)"
