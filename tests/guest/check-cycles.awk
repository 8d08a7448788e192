#!/usr/bin/awk -f
# Judges a CANopen master's bus from a `candump -L` log alone (tests/guest): start-up, then
# every cycle. Variables (-v):
#   drives="1 2 3"   node ids of the drives
#   min_cycles=N     at least N cycles (SYNCs)
#   foreign=1        ignore frames that are not the drives' (extended, remote, other node ids);
#                    without it any such frame in the cyclic phase is an error
# Start-up (before the first SYNC): NMT enter pre-operational to all (000#8000) first; per
# drive SDO requests (0x600+n) and responses (0x580+n), then NMT start (000#01nn) after its
# last SDO response.
# Cycle (from the first SYNC): one RPDO per drive (0x200+n, 4 bytes), SYNC (080, no data), one
# TPDO per drive (0x180+n, 8 bytes), then the next cycle's RPDOs; heartbeats (0x700+n, 0x77F)
# anywhere; the cyclic phase ends at NMT enter pre-operational (000#80..) or at the end; after
# it only the drives' EMCY (0x080+n: the master's heartbeat is gone) may follow.
# Prints "ok: ..." and exits 0, or "FAIL: line L: why" and exits 1.
function fail(why) {
  printf "FAIL: line %d: %s\n", NR, why
  failed = 1
  exit 1
}
function hex(s,    i, c, v) {
  v = 0
  s = toupper(s)
  for (i = 1; i <= length(s); i++) {
    c = index("0123456789ABCDEF", substr(s, i, 1))
    if (c == 0) return -1
    v = v * 16 + c - 1
  }
  return v
}
function reset_cycle(    n) {
  for (n in ours) { rp[n] = 0; tp[n] = 0 }
}
function any(arr,    n) {
  for (n in ours) if (arr[n]) return 1
  return 0
}
function missing(arr,    n) {
  for (n in ours) if (!arr[n]) return n
  return ""
}
BEGIN {
  if (drives == "") drives = "1 2 3"
  nd = split(drives, list, " ")
  for (i = 1; i <= nd; i++) ours[list[i] + 0] = 1
  phase = "startup"  # startup, cyclic, done
  cycles = 0
  reset_cycle()
}
/^DROPCOUNT/ { fail("candump dropped frames, the log is incomplete: " $0) }
{
  if (NF != 3 || $1 !~ /^\([0-9.]+\)$/) fail("not a candump -L line: " $0)
  split($3, f, "#")
  idtxt = f[1]; data = f[2]
  if (length(idtxt) == 8 || data ~ /^R/) {  # extended or remote: no CANopen frame of ours
    if (!foreign) fail("extended or remote frame " $3)
    next
  }
  id = hex(idtxt); dlc = length(data) / 2
  if (id < 0 || length(data) % 2) fail("bad frame " $3)
  fn = int(id / 128) * 128; node = id % 128
  if (id >= 1792 && id <= 1919) next  # heartbeats (0x700 + node), of any node
  if (id == 0) {  # NMT
    cs = substr(data, 1, 2); tgt = hex(substr(data, 3, 2))
    if (phase == "startup") {
      if (cs == "80" && tgt == 0) { saw_preop = 1; next }
      if (!saw_preop) fail("NMT " data " before NMT enter pre-operational to all")
      if (cs == "01" && (tgt in ours)) {
        if (!sdo_rsp[tgt]) fail("NMT start of node " tgt " before its SDO configuration")
        started[tgt] = 1
        next
      }
      fail("unexpected NMT " data " in the start-up")
    }
    if (phase == "cyclic" && cs == "80") {
      if (state == "rpdo" && any(rp)) fail("RPDOs of a cycle without its SYNC")
      if (state == "tpdo" && (n = missing(tp)) != "") fail("cycle " cycles ": no TPDO of node " n)
      phase = "done"
      next
    }
    fail("unexpected NMT " data " in phase " phase)
  }
  if (id == 128) {  # SYNC
    if (phase == "startup") fail("first SYNC before the RPDOs of its cycle")
    if (phase == "done") fail("SYNC after the end of the cyclic phase")
    if (dlc != 0) fail("SYNC with data " data)
    if (state != "rpdo") fail("SYNC of cycle " cycles + 1 " without RPDOs")
    if ((n = missing(rp)) != "") fail("SYNC of cycle " cycles + 1 " before the RPDO of node " n)
    state = "tpdo"; cycles++
    for (n in ours) tp[n] = 0
    next
  }
  if (!(node in ours) || (fn != 0 && fn != 128 && fn != 384 && fn != 512 && fn != 1408 && fn != 1536)) {
    if (foreign) next
    fail("frame " $3 " is not a frame of the drives")
  }
  if (phase == "done") {  # the master left: the drives may report its heartbeat lost (EMCY)
    if (fn == 128) next
    fail("frame " $3 " after the end of the cyclic phase")
  }
  if (phase == "startup") {
    if (fn == 1536) { if (!saw_preop) fail("SDO before NMT pre-operational"); sdo_req[node]++; next }
    if (fn == 1408) {
      if (!sdo_req[node]) fail("SDO response of node " node " without a request")
      if (started[node]) fail("SDO response of node " node " after its NMT start")
      sdo_rsp[node]++
      next
    }
    if (fn == 512) {  # the first cycle's RPDOs come before its SYNC
      for (n in ours) if (!started[n]) fail("RPDO before NMT start of node " n)
      phase = "cyclic"; state = "rpdo"; cycles = 0; reset_cycle()
    } else {
      fail("frame " $3 " in the start-up")
    }
  }
  # cyclic
  if (fn == 512) {
    if (dlc != 4) fail("RPDO of node " node " with " dlc " bytes (4 expected)")
    if (state == "tpdo") {
      if ((n = missing(tp)) != "") fail("cycle " cycles ": RPDO of the next cycle before the TPDO of node " n)
      state = "rpdo"; reset_cycle()
    }
    if (rp[node]) fail("second RPDO of node " node " in cycle " cycles + 1)
    rp[node] = 1
    next
  }
  if (fn == 384) {
    if (dlc != 8) fail("TPDO of node " node " with " dlc " bytes (8 expected)")
    if (state != "tpdo") fail("TPDO of node " node " before the SYNC of cycle " cycles + 1)
    if (tp[node]) fail("second TPDO of node " node " in cycle " cycles)
    tp[node] = 1
    next
  }
  fail("frame " $3 " (SDO or EMCY) in the cyclic phase")
}
END {
  if (failed) exit 1
  if (phase == "startup") { NR = NR + 1; fail("no cyclic phase (no SYNC)") }
  if (phase == "cyclic") {
    if (state == "rpdo" && any(rp)) { NR = NR + 1; fail("RPDOs of a cycle without its SYNC at the end") }
    if (state == "tpdo" && (n = missing(tp)) != "") { NR = NR + 1; fail("last cycle " cycles ": no TPDO of node " n) }
  }
  if (cycles < min_cycles) { NR = NR + 1; fail(cycles " cycles, fewer than " min_cycles) }
  printf "ok: start-up of nodes %s (NMT, SDO, NMT start) and %d cycles (RPDO x %d, SYNC, TPDO x %d)\n", drives, cycles, nd, nd
}
