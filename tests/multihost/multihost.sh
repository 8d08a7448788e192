#!/usr/bin/env bash
# The stack split over three hosts, each a network namespace on one bridge (in a namespace of
# its own), link-local addresses only:
#   rig      169.254.77.1  pkm launch sim --services gateway,estimator
#   control  169.254.77.2  pkm launch sim --services controller,supervisor (and the Discovery
#                          Server, `fastdds discovery`, where one is used)
#   operator 169.254.77.3  the pkm command line
# Usage: multihost.sh BUILD_DIR CASE...   (CASE: multicast ds ds-none ds-backup ds-kill
#                                          link-down loss clock secured)
# Every case runs the demo circle through the real processes, compares its tracking with the
# one-host stack run first in the same invocation (a warning beyond 2x; a failure beyond the
# demo's 10 mm), and stops the stack cleanly.
# Needs root and network namespaces; exits 77 (ctest: skipped) with the reason when the kernel
# refuses them. Creates and removes everything itself (namespaces pkmt-<pid>-*).
set -uo pipefail

build=${1:?usage: multihost.sh BUILD_DIR CASE...}
shift
[ $# -gt 0 ] || { echo "multihost.sh: name at least one case" >&2; exit 2; }
build=$(cd "$build" && pwd)
pkm=$build/services/pkm/pkm
repo=$(cd "$(dirname "$0")/../.." && pwd)
[ -x "$pkm" ] || { echo "multihost.sh: $pkm not built" >&2; exit 1; }

id=pkmt-$$
ns_br=$id-br
declare -A ns=([rig]=$id-rig [ctl]=$id-ctl [op]=$id-op)
declare -A ip=([rig]=169.254.77.1 [ctl]=169.254.77.2 [op]=169.254.77.3)
domain=$((10 + $$ % 200))
work=$(mktemp -d "${TMPDIR:-/tmp}/pkm-multihost-XXXXXX")
pids=()        # processes this script started (killed on exit)
server_pgid=""  # the Discovery Server's process group
failures=0
circle=(circle --center 0.30,0.0 --radius 0.08 --frequency 1 --timeout 15)

log() { echo "[multihost $(date +%T.%3N)] $*"; }
fail() { log "FAIL: $*"; failures=$((failures + 1)); }
die() { log "FAIL: $*"; exit 1; }

cleanup() {
  local p
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  [ -n "$server_pgid" ] && kill -INT -- "-$server_pgid" 2>/dev/null
  for _ in $(seq 100); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  # The services of a launcher killed here would outlive it: kill them by the pids it logged.
  for p in $(sed -nE 's/^\[launch\] [a-z]+ \(pid ([0-9]+)\).*/\1/p' "$work"/*.log 2>/dev/null); do
    kill -KILL "$p" 2>/dev/null
  done
  [ -n "$server_pgid" ] && kill -KILL -- "-$server_pgid" 2>/dev/null
  for n in "${ns[@]}" "$ns_br"; do ip netns del "$n" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- the network -----------------------------------------------------------------------------
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: needs root (network namespaces, iptables)"
  exit 77
fi
if ! ip netns add "$ns_br" 2>"$work/netns.err"; then
  echo "SKIP: the kernel refuses network namespaces: $(cat "$work/netns.err")"
  exit 77
fi
command -v iptables >/dev/null || die "iptables missing (deploy/scripts/setup.sh installs it)"
command -v fastdds >/dev/null || die "fastdds missing (fastdds-tools; setup.sh installs it)"
ip -n "$ns_br" link set lo up
ip -n "$ns_br" link add br0 type bridge mcast_snooping 0 || die "cannot create a bridge"
ip -n "$ns_br" link set br0 up
for h in rig ctl op; do
  ip netns add "${ns[$h]}" || die "cannot create namespace ${ns[$h]}"
  ip -n "${ns[$h]}" link set lo up
  ip link add eth0 netns "${ns[$h]}" type veth peer name "v$h" netns "$ns_br" ||
    die "cannot create a veth pair"
  ip -n "$ns_br" link set "v$h" master br0 up
  ip -n "${ns[$h]}" addr add "${ip[$h]}/24" dev eth0
  ip -n "${ns[$h]}" link set eth0 up
done

on() { local h=$1; shift; ip netns exec "${ns[$h]}" "$@"; }
ipt() { local h=$1; shift; ip netns exec "${ns[$h]}" iptables "$@"; }

multicast_on() {
  for h in rig ctl op; do
    ipt "$h" -F
    ip -n "${ns[$h]}" route replace 224.0.0.0/4 dev eth0
  done
}
# No multicast at all: no route, and a firewall rule that drops it both ways.
multicast_off() {
  for h in rig ctl op; do
    ip -n "${ns[$h]}" route del 224.0.0.0/4 dev eth0 2>/dev/null
    ipt "$h" -F
    ipt "$h" -A OUTPUT -d 224.0.0.0/4 -j DROP
    ipt "$h" -A INPUT -d 224.0.0.0/4 -j DROP
  done
}

# The link between the rig and the control host goes down: every packet between them dropped on
# both hosts, multicast included (a rule on one host only would let the other's multicast
# discovery through, which keeps the silent peer's participant, and its writers' automatic
# liveliness, alive).
link_cut() {
  ipt rig -A INPUT -s "${ip[ctl]}" -j DROP
  ipt rig -A OUTPUT -d "${ip[ctl]}" -j DROP
  ipt ctl -A INPUT -s "${ip[rig]}" -j DROP
  ipt ctl -A OUTPUT -d "${ip[rig]}" -j DROP
}
link_restore() {
  ipt rig -D INPUT -s "${ip[ctl]}" -j DROP
  ipt rig -D OUTPUT -d "${ip[ctl]}" -j DROP
  ipt ctl -D INPUT -s "${ip[rig]}" -j DROP
  ipt ctl -D OUTPUT -d "${ip[rig]}" -j DROP
}

# --- the stack -------------------------------------------------------------------------------
ds_args=()  # --discovery-server LIST of the services, or nothing (multicast)

# start_host HOST SERVICES [WRAPPER...]: pkm launch sim on HOST (log in $work/HOST.log).
start_host() {
  local h=$1 services=$2
  shift 2
  : >"$work/$h.log"
  # ip netns exec execs the command: $! is the launcher itself (SIGINT goes to it).
  ip netns exec "${ns[$h]}" "$@" "$pkm" launch sim --services "$services" --domain "$domain" \
    --ready-timeout 60 "${ds_args[@]}" >>"$work/$h.log" 2>&1 &
  local p=$!
  pids+=("$p")
  eval "pid_$h=$p"
}

# op ARGS...: a pkm command on the operator host (60 s at most: a hang is a failure).
op() { on op timeout 60 "$pkm" "$@" --domain "$domain" "${op_ds[@]}"; }
op_ds=()

# stop_host HOST: SIGINT, and the launcher must report that every service exited cleanly.
stop_host() {
  local h=$1 p
  p=$(eval echo "\$pid_$h")
  kill -INT "$p"
  wait "$p"
  local rc=$?
  if [ $rc -ne 0 ] || ! grep -q "stopped: every service exited cleanly" "$work/$h.log"; then
    fail "$h: unclean stop (exit $rc)"
    tail -20 "$work/$h.log"
  fi
}

# wait_ready: pkm status --wait-ready from the operator host; prints the seconds it took.
wait_ready() {
  local t0 t1
  t0=$(date +%s.%N)
  if ! op status --wait-ready --timeout "${1:-30}" >"$work/ready.out" 2>&1; then
    cat "$work/ready.out"
    return 1
  fi
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1 - $t0:.2f}')"
}

# follow_circle HOST DURATION: pkm circle --wait --json on HOST into $work/circle.json.
follow_circle() {
  local h=$1 d=$2
  shift 2
  on "$h" timeout 60 "$pkm" "${circle[@]}" --duration "$d" --wait --json --domain "$domain" \
    "${op_ds[@]}" >"$work/circle.json" 2>"$work/circle.err"
}

# run_circle DURATION: enable, circle with --wait --json; prints the RMS error in mm.
run_circle() {
  op enable >"$work/enable.out" 2>&1 || { cat "$work/enable.out"; return 1; }
  follow_circle op "$1" || { cat "$work/circle.err"; return 1; }
  json_get "$work/circle.json" 'd["tracking"]["rms_error"]*1e3'
}

json_get() { python3 -c "import json,sys; d=json.load(open('$1')); print($2)"; }
# The newest sample of a state topic on the operator host, as JSON (one line).
latest() { op echo "$1" --count 1 --json --timeout 10; }
within() { python3 -c "import sys; sys.exit(0 if $1 <= $2 else 1)"; }

baseline_mm=""
one_host_baseline() {
  log "one host: the whole stack and the command line on the rig host"
  multicast_on
  ds_args=()
  op_ds=()
  start_host rig gateway,estimator,controller,supervisor
  on rig timeout 60 "$pkm" status --wait-ready --timeout 30 --domain "$domain" >/dev/null ||
    die "one-host stack not up: $(tail -5 "$work/rig.log")"
  on rig timeout 60 "$pkm" enable --domain "$domain" >/dev/null || die "one host: enable failed"
  follow_circle rig 3 || die "one host: the circle failed: $(cat "$work/circle.err")"
  baseline_mm=$(json_get "$work/circle.json" 'd["tracking"]["rms_error"]*1e3')
  stop_host rig
  log "one host: tracking RMS $baseline_mm mm (the reference: 2x = bound of every case)"
}

# three_hosts: rig and control hosts started (ds_args in force), up within 60 s from the
# operator host; prints nothing, sets up_s.
three_hosts() {
  start_host rig gateway,estimator
  start_host ctl controller,supervisor "$@"
  up_s=$(wait_ready 60) || { fail "three hosts: stack not up: $up_s"; tail "$work/rig.log" "$work/ctl.log"; return 1; }
  log "stack up after $up_s s (seen from the operator host)"
}

# Within the demo's own bound (10 mm, what `pkm launch --demo` passes on), as the loss and
# secured cases: these cases test that the stack works across hosts, not how well this
# shared 2-core VM keeps real time (that is bench_stack's). The comparison with the one-host
# stack (2x, floor 1 mm) is logged as a warning when it is off: undisturbed real-time runs
# here ranged 0.13-0.81 mm one-host in one session, and a discovery-server case once
# measured 1.26 mm in CI against a 0.135 mm one-host run.
check_tracking() {  # NAME RMS_MM
  if within "$2" "max(2 * $baseline_mm, 1.0)"; then
    log "$1: tracking RMS $2 mm (one host $baseline_mm mm): within 2x (floor 1 mm)"
  elif within "$2" "10.0"; then
    log "$1: warning: tracking RMS $2 mm is above 2x the one-host $baseline_mm mm (floor 1 mm), within the demo's 10 mm"
  else
    fail "$1: tracking RMS $2 mm is above the demo's 10 mm (one host $baseline_mm mm)"
  fi
}

# start_server ID LIST: the Discovery Server of entry ID of LIST on the control host, started
# as the rig starts it (deploy/scripts/pkm-discovery-server: Fast DDS's fast-discovery-server
# with pkm's server profile). SIGINT stops it.
start_server() {
  PKM_DISCOVERY_SERVER=$2 ip netns exec "${ns[ctl]}" setsid "$repo/deploy/scripts/pkm-discovery-server" \
    --id "$1" >>"$work/server.log" 2>&1 &
  server_pgid=$!
}
stop_server() {  # SIGNAL: Fast DDS 2.9's server ignores SIGTERM; SIGINT stops it
  [ -n "$server_pgid" ] || return 0
  kill "-$1" -- "-$server_pgid" 2>/dev/null
  wait "$server_pgid" 2>/dev/null
  server_pgid=""
}

# The newest value of a DriveStatus field on the operator host.
drive_field() { latest drive_status | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())$1)"; }

# Waits (poll, deadline) until the controller reports a trajectory.
wait_controller_running() {
  local until=$((SECONDS + 20))
  while [ $SECONDS -lt $until ]; do
    latest controller_status >"$work/cs.json" 2>/dev/null &&
      python3 -c "import json; d=json.loads(open('$work/cs.json').readline()); exit(0 if d['trajectory_id'] and d['mode'] == 'RUNNING' else 1)" 2>/dev/null &&
      return 0
  done
  log "the controller's last status: $(cat "$work/cs.json" 2>/dev/null)"
  return 1
}

# --- the cases -------------------------------------------------------------------------------
case_multicast() {
  multicast_on
  ds_args=()
  op_ds=()
  three_hosts || return
  local rms
  rms=$(run_circle 3) || { fail "multicast: the circle failed"; return; }
  check_tracking multicast "$rms"
  stop_host rig
  stop_host ctl
}

case_ds() {
  multicast_off
  start_server 0 "${ip[ctl]}:11811"
  ds_args=(--discovery-server "${ip[ctl]}:11811")
  op_ds=()
  export PKM_DISCOVERY_SERVER="${ip[ctl]}:11811"  # the command line takes the variable
  three_hosts || { unset PKM_DISCOVERY_SERVER; stop_server INT; return; }
  local rms
  rms=$(run_circle 3) || fail "ds: the circle failed"
  [ -n "$rms" ] && check_tracking "discovery server" "$rms"
  unset PKM_DISCOVERY_SERVER
  # Fast DDS's own variable works the same way for the command line.
  if ROS_DISCOVERY_SERVER="${ip[ctl]}:11811" op status --wait-ready --timeout 20 >/dev/null; then
    log "ds: ROS_DISCOVERY_SERVER alone brings the command line up too"
  else
    fail "ds: the command line with ROS_DISCOVERY_SERVER does not see the stack"
  fi
  # Multicast is really gone: a command line without the server sees nothing.
  if op status --wait-ready --timeout 3 >/dev/null 2>&1; then
    fail "ds: a command line without the server saw the stack: multicast is not off"
  fi
  stop_host rig
  stop_host ctl
  stop_server INT
}

case_ds_none() {
  multicast_off
  ds_args=(--discovery-server "${ip[ctl]}:11811")
  op_ds=(--discovery-server "${ip[ctl]}:11811")
  start_host rig gateway,estimator
  start_host ctl controller,supervisor
  local t0 rc
  t0=$(date +%s)
  op status --wait-ready --timeout 5 >"$work/none.out" 2>&1
  rc=$?
  local took=$(($(date +%s) - t0))
  log "ds-none: pkm status --wait-ready: exit $rc after $took s: $(cat "$work/none.out")"
  [ $rc -eq 1 ] || fail "ds-none: expected exit 1, got $rc"
  [ "$(wc -l <"$work/none.out")" -eq 1 ] || fail "ds-none: not one line"
  grep -q "missing .*supervisor_state writer" "$work/none.out" ||
    fail "ds-none: the message does not name the missing endpoints"
  grep -q "no answer from discovery server 0 at ${ip[ctl]}:11811" "$work/none.out" ||
    fail "ds-none: the message does not name the unreachable server"
  [ $took -le 15 ] || fail "ds-none: took $took s for a 5 s timeout"
  # A malformed address: one line; a usage error (2) on any command line, exit 1 for a
  # service that reads it from the environment.
  op_ds=()
  op status --wait-ready --discovery-server "${ip[ctl]}:99999" >"$work/bad.out" 2>&1
  rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l <"$work/bad.out")" -eq 1 ] && grep -q "99999" "$work/bad.out" ||
    fail "ds-none: bad --discovery-server: exit $rc: $(cat "$work/bad.out")"
  PKM_DISCOVERY_SERVER=nonsense op status --wait-ready >"$work/bad.out" 2>&1
  rc=$?
  [ $rc -eq 2 ] && grep -q "PKM_DISCOVERY_SERVER" "$work/bad.out" ||
    fail "ds-none: bad PKM_DISCOVERY_SERVER: exit $rc: $(cat "$work/bad.out")"
  on op timeout 10 "$build/services/estimator/pkm-estimator" --config /dev/null \
    --discovery-server "1.2.3.4:x" >"$work/bad.out" 2>&1
  rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l <"$work/bad.out")" -eq 1 ] && grep -q -- "--discovery-server" "$work/bad.out" ||
    fail "ds-none: bad --discovery-server for a service: exit $rc: $(cat "$work/bad.out")"
  # The same list from the environment (the option's default) is the same usage error, naming
  # the variable: exit 2, one line.
  PKM_DISCOVERY_SERVER="1.2.3.4:x" on op timeout 10 "$build/services/estimator/pkm-estimator" \
    --config "$repo/deploy/config/hkust-rig.yaml" --domain "$domain" >"$work/bad.out" 2>&1
  rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l <"$work/bad.out")" -eq 1 ] && grep -q "PKM_DISCOVERY_SERVER" "$work/bad.out" ||
    fail "ds-none: bad PKM_DISCOVERY_SERVER for a service: exit $rc: $(cat "$work/bad.out")"
  stop_host rig
  stop_host ctl
}

case_ds_backup() {
  # Server 0 (on the operator host) is not there; server 1, the backup, on the control host.
  multicast_off
  start_server 1 "${ip[op]}:11811;${ip[ctl]}:11811"
  ds_args=(--discovery-server "${ip[op]}:11811;${ip[ctl]}:11811")
  op_ds=("${ds_args[@]}")
  three_hosts || { stop_server INT; return; }
  local rms
  rms=$(run_circle 3) || fail "ds-backup: the circle failed"
  [ -n "$rms" ] && check_tracking "backup discovery server" "$rms"
  stop_host rig
  stop_host ctl
  stop_server INT
}

case_ds_kill() {
  multicast_off
  start_server 0 "${ip[ctl]}:11811"
  ds_args=(--discovery-server "${ip[ctl]}:11811")
  op_ds=("${ds_args[@]}")
  three_hosts || { stop_server INT; return; }
  op enable >/dev/null || fail "ds-kill: enable failed"
  op "${circle[@]}" --duration 6 --wait --json >"$work/circle.json" 2>"$work/circle.err" &
  local cpid=$!
  wait_controller_running || fail "ds-kill: the controller does not run the circle"
  stop_server KILL
  log "ds-kill: discovery server killed with SIGKILL during the circle"
  if wait "$cpid"; then
    check_tracking "ds-kill (server killed mid-circle)" \
      "$(json_get "$work/circle.json" 'd["tracking"]["rms_error"]*1e3')"
  else
    fail "ds-kill: the circle running when the server died failed: $(cat "$work/circle.err")"
  fi
  kill -0 "$pid_rig" && kill -0 "$pid_ctl" || fail "ds-kill: a host's stack died with the server"
  # Restarted as pkm-discovery.service restarts it: after more than the server's 2 s lease
  # (RestartSec=3), so that the clients have dropped the dead one (see pkm-discovery-server.xml).
  sleep 3
  start_server 0 "${ip[ctl]}:11811"
  log "ds-kill: server restarted"
  local up t0=$SECONDS
  up=$(wait_ready 30) || fail "ds-kill: a new command line does not see the stack after the restart"
  [ -n "$up" ] && log "ds-kill: a new command line sees the stack $up s after the restart"
  # Seen is not enough: the rig host's writers must know the new command line's readers.
  until op echo drive_status --count 1 --timeout 2 >/dev/null 2>&1; do
    [ $((SECONDS - t0)) -lt 30 ] || { fail "ds-kill: no drive_status reaches a new command line 30 s after the restart"; break; }
  done
  log "ds-kill: drive_status reaches a new command line $((SECONDS - t0)) s after the restart"
  local rms
  rms=$(run_circle 3) || fail "ds-kill: no circle after the restart"
  [ -n "$rms" ] && check_tracking "ds-kill (after the restart)" "$rms"
  stop_host rig
  stop_host ctl
  stop_server INT
}

case_link_down() {
  multicast_on
  ds_args=()
  op_ds=()
  three_hosts || return
  op enable >/dev/null || fail "link-down: enable failed"
  # A slow circle (0.08 m/s): zero torque is no brake, and the simulated arm (friction 0.02 N m)
  # coasts freely. Cut during the 1 Hz demo circle (0.5 m/s), it coasted to where the
  # estimator's FK fails (ee_state invalid), and no controller can move it after the reset.
  op circle --center 0.30,0.0 --radius 0.05 --frequency 0.25 --timeout 15 --duration 30 --json \
    >/dev/null 2>&1 || fail "link-down: circle rejected"
  wait_controller_running || fail "link-down: the controller does not run the circle"
  # Cut rig <-> control (the operator keeps both). Only the watchdog trips after the cut count
  # (under load the gateway may have tripped before, on late commands).
  local before
  before=$(grep -c "watchdog: zero torque from the next cycle" "$work/rig.log")
  link_cut
  log "link-down: rig <-> control cut"
  local until=$((SECONDS + 10)) line=""
  while [ $SECONDS -lt $until ]; do
    line=$(grep "watchdog: zero torque from the next cycle" "$work/rig.log" | sed -n "$((before + 1))p")
    [ -n "$line" ] && break
    sleep 0.1
  done
  if [ -z "$line" ]; then
    fail "link-down: the gateway reported no watchdog trip"
  else
    local n
    n=$(sed -E 's/.*\(([0-9]+), [0-9]+\)$/\1/' <<<"$line")
    log "link-down: gateway: $line"
    [ "$n" -le 5 ] || fail "link-down: zero torque only $n cycles after the last valid command"
    echo "$n" >>"$work/trip-cycles"
  fi
  # The gateway says why, and applies zero torque; the supervisor names the lost peers.
  local msg
  until=$((SECONDS + 10))
  while [ $SECONDS -lt $until ]; do
    msg=$(drive_field '["message"]')
    grep -q "supervisor lost" <<<"$msg" && break
  done
  log "link-down: drive_status message: $msg"
  grep -Eq "watchdog|supervisor lost" <<<"$msg" || fail "link-down: drive_status does not say why"
  latest joint_state | python3 -c "import json,sys; d=json.loads(sys.stdin.readline()); exit(0 if all(t==0 for t in d['torque']) else 1)" ||
    fail "link-down: torque not zero"
  local sup
  until=$((SECONDS + 10))
  while [ $SECONDS -lt $until ]; do
    sup=$(latest supervisor_state)
    grep -q "gateway lost" <<<"$sup" && grep -q "estimator lost" <<<"$sup" && break
  done
  log "link-down: supervisor: $(python3 -c "import json,sys; d=json.loads(sys.argv[1]); print(d['mode'], '-', d['reason'])" "$sup")"
  grep -q "gateway lost" <<<"$sup" && grep -q "estimator lost" <<<"$sup" ||
    fail "link-down: the supervisor does not name the lost peers"
  # The link comes back: the drives stay disabled until reset and enable.
  link_restore
  log "link-down: link restored"
  until=$((SECONDS + 3))
  while [ $SECONDS -lt $until ]; do
    drive_field '["state"]' | grep -q ENABLED && { fail "link-down: drives enabled again without reset"; break; }
  done
  until=$((SECONDS + 20))
  until op reset >/dev/null 2>&1; do
    [ $SECONDS -lt $until ] || { fail "link-down: reset refused for 20 s"; break; }
  done
  local rms
  rms=$(run_circle 3) || fail "link-down: no circle after reset + enable"
  [ -n "$rms" ] && check_tracking "link-down (after reset + enable)" "$rms"
  stop_host rig
  stop_host ctl
}

case_loss() {
  multicast_on
  ds_args=()
  op_ds=()
  three_hosts || return
  op enable >/dev/null || fail "loss: enable failed"
  op "${circle[@]}" --duration 14 --wait --json >"$work/circle.json" 2>"$work/circle.err" &
  local cpid=$!
  wait_controller_running || fail "loss: the controller does not run the circle"
  latest drive_status >"$work/ds0.json"
  for chain in INPUT OUTPUT; do
    ipt rig -A "$chain" -p udp -m statistic --mode random --probability 0.05 -j DROP
  done
  log "loss: 5 % random UDP loss on the rig host, both ways, for 10 s"
  sleep 10  # the measured window of real-time running (not a synchronisation)
  ipt rig -F
  latest drive_status >"$work/ds1.json"
  wait "$cpid" || fail "loss: the circle failed: $(cat "$work/circle.err")"
  python3 - "$work/ds0.json" "$work/ds1.json" >"$work/loss.txt" <<'EOF'
import json, sys
a = json.loads(open(sys.argv[1]).readline()); b = json.loads(open(sys.argv[2]).readline())
cycles = b["cycles"] - a["cycles"]; late = b["late_cycles"] - a["late_cycles"]
print(cycles, late, b["rejected_commands"] - a["rejected_commands"],
      b["watchdog_trips"] - a["watchdog_trips"], f"{100.0 * late / max(1, cycles):.2f}")
EOF
  read -r cycles late rejected trips pct <"$work/loss.txt"
  log "loss: over the window $cycles cycles, $late late ($pct %), $rejected rejected, $trips watchdog trips"
  within 1.0 "$pct" || fail "loss: late cycles ($pct %) do not show the loss"
  local rms
  rms=$(json_get "$work/circle.json" 'd["tracking"]["rms_error"]*1e3' 2>/dev/null) && {
    log "loss: tracking RMS $rms mm over the circle (one host $baseline_mm mm)"
    # Bounded: the demo's own bound (pkm launch sim --demo, 10 mm); measured on an idle
    # machine well below it (README, "Several hosts").
    within "$rms" 10.0 || fail "loss: tracking RMS $rms mm above 10 mm"
  }
  grep -q "exited unexpectedly" "$work/rig.log" "$work/ctl.log" && fail "loss: a process died"
  # Stop: nothing moves afterwards.
  op estop >/dev/null 2>&1 || fail "loss: estop refused"
  local until=$((SECONDS + 5)) still=""
  while [ $SECONDS -lt $until ]; do
    latest joint_state >"$work/js0.json"
    python3 -c "import json; d=json.loads(open('$work/js0.json').readline()); exit(0 if all(v==0 for v in d['velocity']) and all(t==0 for t in d['torque']) else 1)" && { still=1; break; }
  done
  if [ -n "$still" ]; then
    sleep 0.5  # then the position must not have changed
    latest joint_state >"$work/js1.json"
    python3 -c "import json; a=json.loads(open('$work/js0.json').readline()); b=json.loads(open('$work/js1.json').readline()); exit(0 if a['position']==b['position'] and all(t==0 for t in b['torque']) else 1)" ||
      fail "loss: the arm moves after the stop"
    log "loss: after estop the arm stands still, zero torque"
  else
    fail "loss: the arm does not come to rest after estop"
  fi
  stop_host rig
  stop_host ctl
}

case_clock() {
  multicast_on
  ds_args=()
  op_ds=()
  # The control host's CLOCK_MONOTONIC runs 2 s ahead of the rig's (a time namespace).
  three_hosts unshare --time --monotonic 2 || return
  local sup_pid off
  sup_pid=$(sed -nE 's/.*supervisor \(pid ([0-9]+)\).*/\1/p' "$work/ctl.log" | head -1)
  off=$(cat "/proc/$sup_pid/timens_offsets" 2>/dev/null | awk '/monotonic/ {print $2}')
  [ "$off" = "2" ] || fail "clock: the control host's offset is not in force (timens_offsets: $off)"
  latest drive_status >"$work/ds0.json"
  local rms
  rms=$(run_circle 3) || fail "clock: the circle failed"
  [ -n "$rms" ] && check_tracking "clock +2 s on the control host" "$rms"
  latest drive_status >"$work/ds1.json"
  # The gateway judges a command by cycle numbers, never by another host's clock, and the
  # controller and supervisor time a trajectory by the rig's stamps: with the control host's
  # clock 2 s ahead nothing may be rejected beyond the few late commands of a loaded host
  # (a comparison across clocks would reject every command, or none would run).
  local rej cycles
  read -r rej cycles < <(python3 -c "import json; a=json.loads(open('$work/ds0.json').readline()); b=json.loads(open('$work/ds1.json').readline()); print(b['rejected_commands']-a['rejected_commands'], b['cycles']-a['cycles'])")
  log "clock: rejected commands over the circle: $rej of $cycles cycles"
  within "$rej" "0.01 * $cycles" ||
    fail "clock: $rej of $cycles commands rejected with the control host's clock 2 s ahead"
  stop_host rig
  stop_host ctl
}

# DDS Security across hosts, no multicast (the site of deploy/security/README.md): a PKI made
# here by make-pki.sh, every participant told the three hosts as unicast peers (PKM_DDS_PEERS;
# secured participants discover over unicast only, pkm_participant_secured). From the operator
# host, a participant without credentials -- `pkm enable`, `pkm estop`, a plain participant's
# endpoint list, raw drive_command and operator_command writers (pkm-rogue-writer), all given
# the same peers, so they do reach the rig's participants -- discovers no pkm endpoint and
# changes nothing: the supervisor's mode, the gateway's state and counters and the arm's position
# stay as they were. The monitor identity reads and cannot enable; an operator runs the circle
# (tracking within 2x of the one-host stack). A Discovery Server with security is refused.
case_secured() {
  multicast_off
  local pki=$work/pki
  "$repo/deploy/security/make-pki.sh" "$pki" >"$work/pki.log" 2>&1 ||
    { fail "secured: make-pki.sh failed: $(tail -3 "$work/pki.log")"; return; }
  export PKM_DDS_PEERS="${ip[rig]};${ip[ctl]};${ip[op]}"
  ds_args=(--security "$pki")
  op_ds=(--security "$pki" --identity monitor)
  three_hosts || { unset PKM_DDS_PEERS; return; }
  grep -q "DDS Security on: identity 'gateway'" "$work/rig.log" ||
    fail "secured: the rig's gateway does not say it is secured"
  # The baseline once the stack has settled: the supervisor READY (it leaves INIT when it has
  # seen every peer), then the gateway's status and the arm's position.
  local until=$((SECONDS + 30))
  until latest supervisor_state 2>/dev/null |
    python3 -c "import json,sys; sys.exit(0 if json.loads(sys.stdin.readline())['mode'] == 'READY' else 1)" 2>/dev/null; do
    [ $SECONDS -lt $until ] || { fail "secured: the supervisor is not READY: $(latest supervisor_state)"; break; }
  done
  latest supervisor_state >"$work/sup0.json"
  latest drive_status >"$work/ds0.json"
  latest joint_state >"$work/js0.json"
  # Every drive_status sample from now on (on change, every rejection is one, and at 10 Hz),
  # as the monitor: none may name a rogue command's cycle.
  # (Not through op: a function in the background is a subshell, and SIGINT would stop the
  # subshell, not pkm echo; ip netns exec execs the command, so $! is pkm itself.)
  ip netns exec "${ns[op]}" "$pkm" echo drive_status --json --domain "$domain" "${op_ds[@]}" \
    >"$work/ds-all.json" 2>"$work/ds-all.err" &
  local recorder=$!
  pids+=("$recorder")
  until=$((SECONDS + 20))
  until [ -s "$work/ds-all.json" ]; do
    [ $SECONDS -lt $until ] || { fail "secured: no drive_status for the monitor's recorder"; break; }
    sleep 0.1
  done
  # The rogue, from the operator host, all at once (each waits 3 s for what must not come).
  local rogue=(--domain "$domain")
  on op timeout 60 "$pkm" enable --timeout 3 "${rogue[@]}" >"$work/r-enable.out" 2>&1 &
  local p1=$!
  on op timeout 60 "$pkm" estop --timeout 3 "${rogue[@]}" >"$work/r-estop.out" 2>&1 &
  local p2=$!
  on op timeout 60 "$pkm" topics --live --duration 3 --json "${rogue[@]}" >"$work/r-topics.json" 2>"$work/r-topics.err" &
  local p3=$!
  on op timeout 60 "$build/tests/security/pkm-rogue-writer" --seconds 3 "${rogue[@]}" >"$work/r-writer.json" 2>&1 &
  local p4=$!
  wait $p1; local rc_enable=$?
  wait $p2; local rc_estop=$?
  wait $p3; local rc_topics=$?
  wait $p4; local rc_writer=$?
  [ $rc_enable -eq 1 ] || fail "secured: pkm enable without credentials: exit $rc_enable: $(cat "$work/r-enable.out")"
  [ $rc_estop -eq 1 ] || fail "secured: pkm estop without credentials: exit $rc_estop: $(cat "$work/r-estop.out")"
  log "secured: without credentials, pkm enable: $(head -1 "$work/r-enable.out")"
  if [ $rc_topics -eq 0 ]; then
    python3 - "$work/r-topics.json" <<'EOF2' || fail "secured: a plain participant sees pkm endpoints: $(cat "$work/r-topics.json")"
import json, sys
# The stack's endpoints (its participants are announced by name, their endpoints must not be);
# the rogue's own unsecured pkm enable / estop / writers do show, and do not count.
stack = {"pkm-sim-gateway", "pkm-estimator", "pkm-controller", "pkm-supervisor", "pkm-echo"}
eps = json.load(open(sys.argv[1]))["endpoints"]
sys.exit(1 if any(e["participant"] in stack for e in eps) else 0)
EOF2
  else
    fail "secured: pkm topics --live: exit $rc_topics: $(cat "$work/r-topics.err")"
  fi
  [ $rc_writer -eq 0 ] && grep -q '"drive_command_matched": false, "operator_command_matched": false' "$work/r-writer.json" ||
    fail "secured: the rogue writers: exit $rc_writer: $(cat "$work/r-writer.json")"
  log "secured: rogue writers: $(cat "$work/r-writer.json")"
  # Nothing changed.
  kill -INT "$recorder"
  wait "$recorder"
  latest supervisor_state >"$work/sup1.json"
  latest drive_status >"$work/ds1.json"
  latest joint_state >"$work/js1.json"
  python3 - "$work" <<'EOF2' >"$work/unchanged.txt" || fail "secured: the rogue changed something: $(cat "$work/unchanged.txt")"
import json, sys
w = sys.argv[1]
def load(n): return json.loads(open(f"{w}/{n}.json").readline())
s0, s1, d0, d1, j0, j1 = (load(n) for n in ("sup0", "sup1", "ds0", "ds1", "js0", "js1"))
bad = []
if s1["mode"] != s0["mode"]: bad.append(f"supervisor mode {s0['mode']} -> {s1['mode']}")
# (Not the watchdog or rejection counts: in real time on a loaded machine late commands of the
# stack's own controller raise both.)
if d1["state"] != d0["state"]: bad.append(f"drive_status state {d0['state']} -> {d1['state']}")
seen = 0
for line in open(f"{w}/ds-all.json"):
    d = json.loads(line)
    seen += 1
    if 900000000 <= d["last_rejected_command_cycle"] < 900000020:
        bad.append(f"a rogue drive_command reached the gateway: {d['last_rejection']}")
        break
if seen < 2: bad.append(f"the monitor recorded {seen} drive_status samples over the rogue's try")
if max(abs(a - b) for a, b in zip(j0["position"], j1["position"])) > 1e-9:
    bad.append(f"the arm moved: {j0['position']} -> {j1['position']}")
print("; ".join(bad) if bad else f"mode {s1['mode']}, drives {d1['state']}, position {j1['position']}, "
      f"no rogue cycle in {seen} drive_status samples")
sys.exit(1 if bad else 0)
EOF2
  log "secured: after the rogue: $(cat "$work/unchanged.txt")"
  # The monitor reads (above) and cannot enable; a Discovery Server with security is refused.
  op enable --timeout 3 >"$work/m-enable.out" 2>&1
  local rc=$?
  [ $rc -eq 1 ] && grep -q "may not publish pkm/operator_command" "$work/m-enable.out" ||
    fail "secured: the monitor identity's enable: exit $rc: $(cat "$work/m-enable.out")"
  PKM_DISCOVERY_SERVER="${ip[ctl]}:11811" op status --wait-ready --timeout 3 >"$work/ds-sec.out" 2>&1
  rc=$?
  [ $rc -eq 1 ] && [ "$(wc -l <"$work/ds-sec.out")" -eq 1 ] && grep -q "no secure Discovery Server" "$work/ds-sec.out" ||
    fail "secured: a Discovery Server with security: exit $rc: $(cat "$work/ds-sec.out")"
  # An operator can.
  op_ds=(--security "$pki" --identity operator)
  local rms
  rms=$(run_circle 3) || fail "secured: the operator's circle failed"
  # Bounded at the demo's own 10 mm (as the loss case), not 2x the unsecured one host: security
  # about doubles the loop latency (deploy/security/README.md, "Cost"), and on this loaded
  # machine real-time tracking then varies 0.3-1.2 mm. The circle proves the operator commands
  # the stack across hosts; what security costs is measured, not bounded, here.
  if [ -n "$rms" ]; then
    log "secured: the operator's circle across hosts: tracking RMS $rms mm (one host unsecured $baseline_mm mm)"
    within "$rms" 10.0 || fail "secured: tracking RMS $rms mm above 10 mm"
  fi
  stop_host rig
  stop_host ctl
  unset PKM_DDS_PEERS
}

# --- measurements (not a test: `multihost.sh BUILD_DIR measure`, figures for the notes) -------
# One run, side by side: loop latency p50 / p99 / late cycles one host vs three hosts
# (multicast) vs three hosts (Discovery Server), over MEASURE_SECONDS (default 20) of the circle;
# time from start to "stack up" (seen from the operator host); and the gateway's own count of
# cycles from the last valid command to zero torque when the rig <-> control link goes down,
# over MEASURE_TRIALS (default 10) trials.
measure_one() {  # NAME: the stack is up; a circle of $secs s, then the gateway's figures
  op enable >/dev/null || { fail "$1: enable failed"; return; }
  latest drive_status >"$work/m0.json"
  follow_circle op "$secs" || { fail "$1: circle failed: $(cat "$work/circle.err")"; return; }
  latest drive_status >"$work/m1.json"
  python3 - "$1" "$work/m0.json" "$work/m1.json" "$work/circle.json" "$up_s" <<'EOF2'
import json, sys
name, a, b, c, up = sys.argv[1:]
a = json.loads(open(a).readline()); b = json.loads(open(b).readline()); c = json.load(open(c))
cycles = b["cycles"] - a["cycles"]; late = b["late_cycles"] - a["late_cycles"]
print(f"| {name} | {b['latency_p50_us']:.0f} | {b['latency_p99_us']:.0f} | "
      f"{b['latency_p999_us']:.0f} | {late} of {cycles} ({100.0 * late / max(1, cycles):.2f} %) | "
      f"{b['watchdog_trips'] - a['watchdog_trips']} | {c['tracking']['rms_error'] * 1e3:.3f} | {up} |")
EOF2
}

case_measure() {
  secs=${MEASURE_SECONDS:-20}
  local trials=${MEASURE_TRIALS:-10} rows=()
  echo "| setup | loop p50 us | p99 us | p99.9 us | late cycles | watchdog trips | RMS mm | stack up s |" >"$work/table"
  echo "|---|---|---|---|---|---|---|---|" >>"$work/table"
  # One host: everything, the command line included, in the rig namespace.
  multicast_on
  ds_args=()
  op_ds=()
  local t0
  t0=$(date +%s.%N)
  start_host rig gateway,estimator,controller,supervisor
  on rig timeout 60 "$pkm" status --wait-ready --timeout 60 --domain "$domain" >/dev/null || die "one host not up"
  up_s=$(python3 -c "import time; print(f'{time.time() - $t0:.2f}')")
  ns[op_save]=${ns[op]}
  ns[op]=${ns[rig]}
  measure_one "one host" >>"$work/table"
  ns[op]=${ns[op_save]}
  stop_host rig
  for mode in multicast ds; do
    if [ $mode = ds ]; then
      multicast_off
      start_server 0 "${ip[ctl]}:11811"
      ds_args=(--discovery-server "${ip[ctl]}:11811")
      op_ds=("${ds_args[@]}")
    fi
    three_hosts || continue
    measure_one "three hosts, $mode" >>"$work/table"
    stop_host rig
    stop_host ctl
    stop_server INT
  done
  cat "$work/table"
  # Link down, MEASURE_TRIALS times: the gateway's count at each watchdog trip.
  multicast_on
  ds_args=()
  op_ds=()
  three_hosts || return
  local i n counts=()
  for i in $(seq "$trials"); do
    op enable >/dev/null 2>&1 || fail "trial $i: enable refused"
    op circle --center 0.30,0.0 --radius 0.05 --frequency 0.25 --timeout 15 --duration 60 \
      --json >/dev/null 2>&1 || fail "trial $i: circle rejected"  # slow: see case_link_down
    wait_controller_running || { fail "trial $i: the controller does not run"; continue; }
    local before
    before=$(grep -c "watchdog: zero torque from the next cycle" "$work/rig.log")
    link_cut
    local until=$((SECONDS + 10))
    while [ $SECONDS -lt $until ] &&
      [ "$(grep -c "watchdog: zero torque from the next cycle" "$work/rig.log")" -le "$before" ]; do
      sleep 0.05
    done
    n=$(grep "watchdog: zero torque from the next cycle" "$work/rig.log" | sed -n "$((before + 1))p" |
      sed -E 's/.*\(([0-9]+), [0-9]+\)$/\1/')
    counts+=("${n:-none}")
    link_restore
    # Reset once the supervisor sees the rig again (before, it refuses: peers lost).
    until=$((SECONDS + 20))
    until op reset >/dev/null 2>&1; do
      [ $SECONDS -lt $until ] || { fail "trial $i: reset refused for 20 s"; break; }
    done
  done
  log "link down: cycles from the last valid command to zero torque (gateway's count), $trials trials: ${counts[*]}"
  stop_host rig
  stop_host ctl
}

[ "$1" = measure ] || one_host_baseline
for c in "$@"; do
  log "== case $c"
  before=$failures
  "case_${c//-/_}"
  [ $failures -eq $before ] && log "== case $c: passed" || log "== case $c: FAILED"
done
[ -f "$work/trip-cycles" ] && log "watchdog trips (cycles): $(tr '\n' ' ' <"$work/trip-cycles")"
[ $failures -eq 0 ] || { log "$failures failure(s); logs: $(ls "$work")"; for f in "$work"/*.log; do echo "--- $f"; tail -15 "$f"; done; exit 1; }
log "all cases passed"
